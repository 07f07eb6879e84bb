#pragma once
// Image features across the views of a dataset and their pairwise matches (SPEC stage 4):
// OpenCV SIFT (or ORB) keypoints, nearest-neighbour matching with Lowe's ratio test, then two
// geometric checks: the epipolar distance under the *given* poses with a generous threshold
// derived from the expected pose error (rejects gross mismatches without trusting the poses
// more than they deserve), and a RANSAC essential matrix (tight, independent of pose errors).
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "fvg/core/camera.h"

namespace fvg {

enum class FeatureDetector { kSift, kOrb };
// "sift" or "orb"; throws fvg::Error for anything else.
FeatureDetector ParseFeatureDetector(const std::string& name);
std::string FeatureDetectorName(FeatureDetector detector);

struct FeatureOptions {
  FeatureDetector detector = FeatureDetector::kSift;
  int max_features_per_view = 3000;
  // SIFT contrast threshold (OpenCV default 0.04); lower finds more features on faint texture.
  double sift_contrast_threshold = 0.02;

  bool Check(std::string* why = nullptr) const;
};

struct ViewFeatures {
  std::vector<Eigen::Vector2d> keypoints;  // pixel coordinates (SPEC convention)
  std::vector<float> sizes;                // keypoint support diameter (px), OpenCV KeyPoint::size
  std::vector<float> angles;               // keypoint orientation (deg), OpenCV KeyPoint::angle
  cv::Mat descriptors;                     // one row per keypoint (CV_32F SIFT, CV_8U ORB)
  std::size_t size() const { return keypoints.size(); }
};

// Detects keypoints and descriptors on an 8-bit grey or BGR image.
ViewFeatures DetectFeatures(const cv::Mat& image, const FeatureOptions& options);

// Drops keypoints whose support region touches the object's silhouette contour (mask CV_8UC1,
// non-zero = object): there the image patch mixes the object with what lies behind it, a
// view-dependent "feature" that belongs to no 3D point (occluding contours, T-junctions) and
// biases the poses. Kept: distance to the contour > 0.5 * size + margin_px. Returns how many
// were dropped.
int RemoveFeaturesNearContour(const cv::Mat& mask, double margin_px, ViewFeatures* features);

struct MatchOptions {
  double ratio = 0.8;  // Lowe's ratio test
  // Expected error of each given pose (the epipolar threshold is derived from them: see
  // EpipolarThresholdPx). Generous by design: they bound, not estimate, the error.
  double expected_rotation_error_deg = 3.0;
  double expected_translation_error_m = 0.015;
  double min_scene_depth_m = 0.15;        // nearest scene depth used in that bound
  double ransac_threshold_px = 2.0;       // essential-matrix RANSAC inlier threshold
  double ransac_confidence = 0.999;
  int min_matches_per_pair = 12;          // pairs with fewer verified matches are dropped
  // Pairs whose optical axes differ by more than this are not matched (features rarely
  // survive such viewpoint changes; it also saves time).
  double max_pair_angle_deg = 70.0;

  bool Check(std::string* why = nullptr) const;
};

// Epipolar distance threshold (pixels) used for a pair of views under the given poses:
// 2 x (f * (2 rotation error + 2 translation error / min depth)) + 3 px.
double EpipolarThresholdPx(const MatchOptions& options, double focal_px);

struct PairMatches {
  int view_a = 0;
  int view_b = 0;
  std::vector<std::pair<int, int>> matches;  // (keypoint in a, keypoint in b), verified
  int putative = 0;       // after the ratio test (mutual best)
  int after_epipolar = 0; // after the given-pose epipolar check
  int after_ransac = 0;   // after the essential-matrix RANSAC (== matches.size() when kept)
};

// Matches every pair of views (within max_pair_angle_deg) and verifies the matches. Pairs with
// fewer than min_matches_per_pair verified matches are left out of the result.
std::vector<PairMatches> MatchAllPairs(const std::vector<ViewFeatures>& features,
                                       const std::vector<Camera>& given_cameras,
                                       const MatchOptions& options);

}  // namespace fvg
