#pragma once
// Feature tracks (one scene point seen in several views) from pairwise matches, by union-find,
// and their multi-view triangulation (linear DLT, then Gauss-Newton on the reprojection error).
#include <Eigen/Core>
#include <optional>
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
  int conflicting = 0;         // dropped: two keypoints of one view in the same component
  int too_short = 0;           // dropped: fewer than min_views views
  int kept = 0;
};

// Union-find over (view, keypoint) nodes joined by the verified matches.
std::vector<Track> BuildTracks(const std::vector<ViewFeatures>& features,
                               const std::vector<PairMatches>& matches, int min_views = 2,
                               TrackBuildStats* stats = nullptr);

// Labels tracks with the views' masks (CV_8UC1, non-zero = object; empty Mat = no mask for that
// view). A track is kBackground when every observation is farther than `margin_px` from the
// mask, kObject when most observations fall inside it, kUnknown otherwise.
void LabelTracksWithMasks(const std::vector<cv::Mat>& masks, double margin_px,
                          std::vector<Track>* tracks);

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
