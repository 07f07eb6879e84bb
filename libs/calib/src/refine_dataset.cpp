// Images and dataset folders -> tracks -> RefinePosesFromTracks, stage by stage with progress.
#include <filesystem>

#include "fvg/calib/pose_refinement.h"
#include "fvg/core/error.h"
#include "fvg/core/progress.h"
#include "fvg/io/image_io.h"
#include "parallel.h"

namespace fvg {

PoseRefinementResult RefinePoses(const std::vector<Camera>& given_cameras, const std::vector<cv::Mat>& images,
                                 const std::vector<cv::Mat>& masks, const PoseRefinementOptions& options) {
  const Stopwatch watch;
  std::string why;
  Require(options.Check(&why), "pose refinement options: ", why);
  Require(images.size() == given_cameras.size(),
          "pose refinement: " + std::to_string(images.size()) + " images for " +
              std::to_string(given_cameras.size()) + " cameras");
  Require(masks.empty() || masks.size() == given_cameras.size(),
          "pose refinement: the masks must be none or one per camera");
  for (std::size_t i = 0; i < images.size(); ++i) {
    Require(!images[i].empty(), "pose refinement: view " + std::to_string(i) + " has no image");
    const auto& c = given_cameras[i].intrinsics;
    Require(images[i].cols == c.width && images[i].rows == c.height,
            "pose refinement: view " + std::to_string(i) + ": image is " + std::to_string(images[i].cols) +
                "x" + std::to_string(images[i].rows) + " but its camera is " + std::to_string(c.width) + "x" +
                std::to_string(c.height));
    if (!masks.empty() && !masks[i].empty()) {
      Require(masks[i].cols == c.width && masks[i].rows == c.height && masks[i].type() == CV_8UC1,
              "pose refinement: view " + std::to_string(i) + ": mask must be 8-bit, one channel, of the image's size");
    }
  }
  const int threads = options.num_threads;
  StageTimes times;

  std::vector<ViewFeatures> features;
  int first_octave = options.features.sift_first_octave;
  {
    Progress progress("pose refinement: features", images.size(), options.progress, "views");
    features = DetectViewFeatures(images, masks, options.features, options.contour_margin_px, threads, &progress,
                                  &first_octave);
    times.features_ms = progress.ElapsedMs();
    progress.Done();
  }
  Stopwatch stage;
  const std::vector<ViewPair> pairs = SelectViewPairs(given_cameras, options.matching);
  times.pairs_ms = stage.ElapsedMs();
  std::vector<PairMatches> matches;
  {
    Progress progress("pose refinement: matching", pairs.size(), options.progress, "pairs");
    matches = MatchViewPairs(features, given_cameras, pairs, options.matching, threads, &progress);
    times.matching_ms = progress.ElapsedMs();
    progress.Done(std::to_string(matches.size()) + " of " + std::to_string(pairs.size()) + " pairs matched");
  }
  stage.Restart();
  TrackBuildStats track_stats;
  std::vector<Track> tracks = BuildTracks(features, matches, 2, &track_stats);
  if (!masks.empty()) LabelTracksWithMasks(masks, options.mask_margin_px, &tracks);
  times.tracks_ms = stage.ElapsedMs();

  // The ECC re-location runs inside RefinePosesFromTracks, on the observations that survive
  // its first round.
  const KeypointRelocation relocate = [&](std::vector<Track>* survivors) {
    Progress progress("pose refinement: keypoint re-location", survivors->size(),
                      options.progress && options.keypoint_refinement.enabled, "tracks");
    const KeypointRefinementStats stats =
        RefineTrackKeypoints(images, features, options.keypoint_refinement, survivors, threads, &progress);
    progress.Done(std::to_string(stats.refined) + " of " + std::to_string(stats.observations) + " observations moved");
    return stats;
  };
  PoseRefinementResult result = RefinePosesFromTracks(given_cameras, tracks, options, relocate);
  PoseRefinementSummary& summary = result.summary;
  summary.pairs_selected = static_cast<int>(pairs.size());
  summary.sift_first_octave = first_octave;
  summary.track_building = track_stats;
  summary.pairs_matched = static_cast<int>(matches.size());
  for (const PairMatches& pair : matches) {
    summary.pairs.push_back(pair);
    summary.pairs.back().matches.clear();
  }
  for (std::size_t i = 0; i < features.size(); ++i) summary.views[i].features = static_cast<int>(features[i].size());
  times.triangulation_ms = summary.stages.triangulation_ms;
  times.relocation_ms = summary.stages.relocation_ms;
  times.bundle_ms = summary.stages.bundle_ms;
  times.uncertainty_ms = summary.stages.uncertainty_ms;
  times.acceptance_ms = summary.stages.acceptance_ms;
  summary.stages = times;
  summary.time_ms = watch.ElapsedMs();
  return result;
}

PoseRefinementResult RefineDatasetPoses(const Dataset& dataset, const PoseRefinementOptions& options) {
  const Stopwatch watch;
  const std::string where = (dataset.root / "dataset.json").string();
  Require(!dataset.views.empty(), where + ": no views");
  const std::size_t n = dataset.views.size();
  std::vector<Camera> cameras;
  for (std::size_t i = 0; i < n; ++i) {
    const DatasetView& view = dataset.views[i];
    const std::string view_where = where + ": views[" + std::to_string(i) + "] (" + view.name + ")";
    std::string why;
    Require(view.camera.IsValid(&why), view_where + ": invalid camera: ", why);
    Require(view.cam_from_world.IsValid(&why), view_where + ": invalid cam_from_world: ", why);
    Require(!view.image.empty(), view_where + ": the view has no image (pose refinement needs every image)");
    Require(std::filesystem::exists(dataset.ImagePath(i)),
            view_where + ": image " + dataset.ImagePath(i).string() + " does not exist");
    cameras.push_back(view.GivenCamera());
  }
  std::vector<cv::Mat> images(n), masks(n);
  std::vector<std::string> errors(n);
  calib_internal::ParallelFor(n, options.num_threads, [&](std::size_t i) {
    try {
      images[i] = ReadViewImage(dataset, i);
      if (dataset.HasMask(i) && std::filesystem::exists(dataset.MaskPath(i))) masks[i] = ReadViewMask(dataset, i);
    } catch (const Error& e) {
      errors[i] = e.what();
    }
  });
  for (const std::string& e : errors) {
    if (!e.empty()) throw Error(e);  // the first view that failed, as the reader said it
  }
  bool any_mask = false;
  for (const cv::Mat& m : masks) any_mask = any_mask || !m.empty();
  if (!any_mask) masks.clear();
  const double read_ms = watch.ElapsedMs();
  PoseRefinementResult result = RefinePoses(cameras, images, masks, options);
  result.summary.stages.read_ms = read_ms;
  result.summary.time_ms = watch.ElapsedMs();
  return result;
}

}  // namespace fvg
