// Images and dataset folders -> tracks -> RefinePosesFromTracks.
#include <filesystem>

#include "fvg/calib/pose_refinement.h"
#include "fvg/core/error.h"
#include "fvg/core/progress.h"
#include "fvg/io/image_io.h"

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

  std::vector<ViewFeatures> features(images.size());
  Progress progress("pose refinement: features", images.size());
  for (std::size_t i = 0; i < images.size(); ++i) {
    features[i] = DetectFeatures(images[i], options.features);
    if (!masks.empty() && !masks[i].empty() && options.contour_margin_px >= 0) {
      RemoveFeaturesNearContour(masks[i], options.contour_margin_px, &features[i]);
    }
    progress.Step(i + 1);
  }
  progress.Done();
  const double features_ms = watch.ElapsedMs();
  const std::vector<PairMatches> matches = MatchAllPairs(features, given_cameras, options.matching);
  std::vector<Track> tracks = BuildTracks(features, matches, 2);
  const KeypointRefinementStats keypoint_stats =
      RefineTrackKeypoints(images, features, options.keypoint_refinement, &tracks);
  if (!masks.empty()) LabelTracksWithMasks(masks, options.mask_margin_px, &tracks);
  const double matching_ms = watch.ElapsedMs() - features_ms;

  PoseRefinementResult result = RefinePosesFromTracks(given_cameras, tracks, options);
  result.summary.pairs_matched = static_cast<int>(matches.size());
  result.summary.keypoint_refinement = keypoint_stats;
  for (const PairMatches& pair : matches) {
    result.summary.pairs.push_back(pair);
    result.summary.pairs.back().matches.clear();
  }
  for (std::size_t i = 0; i < features.size(); ++i) {
    result.summary.views[i].features = static_cast<int>(features[i].size());
  }
  result.summary.features_ms = features_ms;
  result.summary.matching_ms = matching_ms;
  result.summary.time_ms = watch.ElapsedMs();
  return result;
}

PoseRefinementResult RefineDatasetPoses(const Dataset& dataset, const PoseRefinementOptions& options) {
  const std::string where = (dataset.root / "dataset.json").string();
  Require(!dataset.views.empty(), where + ": no views");
  std::vector<Camera> cameras;
  std::vector<cv::Mat> images, masks;
  bool any_mask = false;
  for (std::size_t i = 0; i < dataset.views.size(); ++i) {
    const DatasetView& view = dataset.views[i];
    const std::string view_where = where + ": views[" + std::to_string(i) + "] (" + view.name + ")";
    std::string why;
    Require(view.camera.IsValid(&why), view_where + ": invalid camera: ", why);
    Require(view.cam_from_world.IsValid(&why), view_where + ": invalid cam_from_world: ", why);
    Require(!view.image.empty(), view_where + ": the view has no image (pose refinement needs every image)");
    Require(std::filesystem::exists(dataset.ImagePath(i)),
            view_where + ": image " + dataset.ImagePath(i).string() + " does not exist");
    cameras.push_back(view.GivenCamera());
    images.push_back(ReadViewImage(dataset, i));
    if (dataset.HasMask(i) && std::filesystem::exists(dataset.MaskPath(i))) {
      masks.push_back(ReadViewMask(dataset, i));
      any_mask = true;
    } else {
      masks.emplace_back();
    }
  }
  if (!any_mask) masks.clear();
  return RefinePoses(cameras, images, masks, options);
}

}  // namespace fvg
