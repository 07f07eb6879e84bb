#pragma once
// Feature tracks (one scene point seen in several views) from pairwise matches, by union-find,
// and their multi-view triangulation (linear DLT, then Gauss-Newton on the reprojection error).
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "fvg/calib/features.h"
#include "fvg/core/camera.h"

namespace fvg {

struct TrackObservation {
  int view = 0;
  int feature = -1;        // keypoint index in that view (-1 for synthetic tracks)
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
};

// What a track lies on, from the masks: decides which tracks may be table points.
enum class TrackLabel {
  kUnknown,     // no masks
  kObject,      // inside the object's mask in most of its views
  kBackground,  // outside the (dilated) object mask in every view: table or background
};

struct Track {
  std::vector<TrackObservation> observations;  // at most one per view
  TrackLabel label = TrackLabel::kUnknown;
};

struct TrackBuildStats {
  int components = 0;          // connected components of the match graph with >= 2 nodes
  int conflicting = 0;         // matches left out: they would join two keypoints of one view
  int too_short = 0;           // dropped: fewer than min_views views
  int kept = 0;
};

// Union-find over (view, keypoint) nodes joined by the verified matches, pairs with the most
// matches first (the most reliable); a match that would put two keypoints of one view into one
// track is left out (repeated texture chains wrong matches together; dropping the whole
// component instead loses every track it swallowed).
std::vector<Track> BuildTracks(const std::vector<ViewFeatures>& features,
                               const std::vector<PairMatches>& matches, int min_views = 2,
                               TrackBuildStats* stats = nullptr);

// Labels tracks with the views' masks (CV_8UC1, non-zero = object; empty Mat = no mask for that
// view). A track is kBackground when every observation is farther than `margin_px` from the
// mask, kObject when most observations fall inside it, kUnknown otherwise.
void LabelTracksWithMasks(const std::vector<cv::Mat>& masks, double margin_px,
                          std::vector<Track>* tracks);

// Sub-pixel refinement of the observations of each track by affine patch alignment (OpenCV's
// ECC, cv::findTransformECC with MOTION_AFFINE). Detector keypoints of one scene point seen
// from viewpoints 45 degrees apart are not at the same surface point: a blob detector localises
// the foreshortened pattern differently in each view (tenths of a pixel, systematic per track),
// which biases weakly determined poses by tenths of a degree. Here every observation of a
// track is re-located by aligning a patch around the track's reference observation (the one
// with the largest keypoint, i.e. the least foreshortened view) to its image, starting from the
// similarity given by the two keypoints' sizes and orientations: all observations then name
// the surface point under the reference keypoint. Needs locally planar, textured surfaces
// (true at patch scale for the rendered scenes and most objects); failures keep the keypoint.
// Pose refinement re-locates only the observations that survive its first round (outliers and
// untriangulable tracks are not worth the alignment); tracks run in parallel.
struct KeypointRefinementOptions {
  bool enabled = true;
  double size_factor = 0.75;      // template half-size = size_factor * reference keypoint size
  int min_half_size_px = 6;
  int max_half_size_px = 15;
  double max_shift_px = 2.0;      // larger corrections are rejected (keypoint kept)
  double min_correlation = 0.8;   // ECC correlation coefficient to accept
  int max_iterations = 30;
  bool Check(std::string* why = nullptr) const;
};

struct KeypointRefinementStats {
  int observations = 0;  // non-reference observations considered
  int refined = 0;       // moved to the aligned position
  int rejected = 0;      // ECC failed, low correlation, large shift or near the border: kept
  double mean_shift_px = 0.0;  // over the refined ones
};

// `images` are the views' 8-bit grey or BGR images; `features` the keypoints the tracks refer to
// (TrackObservation::feature; observations without a feature index are left alone).
// Tracks are processed in parallel on up to num_threads threads (0: all cores).
KeypointRefinementStats RefineTrackKeypoints(const std::vector<cv::Mat>& images,
                                             const std::vector<ViewFeatures>& features,
                                             const KeypointRefinementOptions& options,
                                             std::vector<Track>* tracks, int num_threads = 0,
                                             Progress* progress = nullptr);

struct TriangulationOptions {
  double min_triangulation_angle_deg = 1.0;  // largest angle between the rays of the track
  // Observations reprojecting farther than this (pixels) after triangulation are rejected;
  // generous when the poses are uncertain (see RefinePosesFromTracks).
  double max_reprojection_error_px = 50.0;
  int gauss_newton_iterations = 5;
};

struct TriangulatedPoint {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  double max_angle_deg = 0.0;    // widest angle between two of its rays
  double rms_error_px = 0.0;
};

// Multi-view DLT on normalised coordinates plus a few Gauss-Newton steps. std::nullopt when the
// track is degenerate (too small angle, behind a camera, or an error above the threshold).
std::optional<TriangulatedPoint> TriangulateTrack(const Track& track,
                                                  const std::vector<Camera>& cameras,
                                                  const TriangulationOptions& options = {});

}  // namespace fvg
