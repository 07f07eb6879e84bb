#pragma once
// Image features across the views of a dataset and their pairwise matches (stage 4).
// OpenCV SIFT (or ORB) keypoints. Only the pairs of views that the given poses say overlap are
// matched (SelectViewPairs). Each pair is matched in two passes:
//   1. the strongest keypoints of both views by brute-force nearest neighbours with Lowe's
//      ratio test (mutual best), checked against the epipolar lines of the *given* poses with a
//      generous threshold derived from the expected pose error (rejects gross mismatches without
//      trusting the poses more than they deserve), then a RANSAC essential matrix (tight,
//      independent of pose errors) that also gives the pair's epipolar geometry;
//   2. guided: every keypoint is compared only with the keypoints near its epipolar line of
//      that essential matrix (ratio test among those, mutual best), which finds the matches the
//      global ratio test loses to repeated texture (windows, bricks, tiles), then a final RANSAC.
// Views are processed in parallel (TBB).
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "fvg/core/camera.h"

namespace fvg {

class Progress;

enum class FeatureDetector { kSift, kOrb };
// "sift" or "orb"; throws fvg::Error for anything else.
FeatureDetector ParseFeatureDetector(const std::string& name);
std::string FeatureDetectorName(FeatureDetector detector);

struct FeatureOptions {
  FeatureDetector detector = FeatureDetector::kSift;
  int max_features_per_view = 3000;
  // SIFT contrast threshold (OpenCV default 0.04); lower finds more features on faint texture.
  double sift_contrast_threshold = 0.02;
  // SIFT's first octave: -1 doubles the image first (OpenCV's choice: blobs down to 0.8 px,
  // ~85% of the keypoints and ~80% of the detection time), 0 starts at the image's own
  // resolution (blobs of 1.6 px and more, ~5x faster, ~1/6 of the keypoints, so matching and
  // re-location shrink alike).
  int sift_first_octave = -1;
  // DetectViewFeatures chooses the first octave itself: -1 while all views together hold at
  // most auto_octave_max_megapixels, else 0. Small sets (13 renders of 0.3 Mpx) need the fine
  // keypoints for their few views; large ones (49 photos of 0.5 Mpx) have many views per scene
  // point and would spend minutes on them (docs/pose-refinement.md).
  bool auto_first_octave = true;
  double auto_octave_max_megapixels = 10.0;

  bool Check(std::string* why = nullptr) const;
};

struct ViewFeatures {
  std::vector<Eigen::Vector2d> keypoints;  // pixel coordinates (pixel (0,0) is the top-left pixel's centre), strongest first
  std::vector<float> sizes;                // keypoint support diameter (px), OpenCV KeyPoint::size
  std::vector<float> angles;               // keypoint orientation (deg), OpenCV KeyPoint::angle
  cv::Mat descriptors;                     // one row per keypoint (CV_32F SIFT, CV_8U ORB)
  std::size_t size() const { return keypoints.size(); }
};

// Detects keypoints and descriptors on an 8-bit grey or BGR image, ordered by detector
// response (strongest first).
ViewFeatures DetectFeatures(const cv::Mat& image, const FeatureOptions& options);

// Drops keypoints whose support region touches the object's silhouette contour (mask CV_8UC1,
// non-zero = object): there the image patch mixes the object with what lies behind it, a
// view-dependent "feature" that belongs to no 3D point (occluding contours, T-junctions) and
// biases the poses. Kept: distance to the contour > 0.5 * size + margin_px. Returns how many
// were dropped. The order of the kept keypoints is preserved.
int RemoveFeaturesNearContour(const cv::Mat& mask, double margin_px, ViewFeatures* features);

// DetectFeatures (+ RemoveFeaturesNearContour where a mask is given and contour_margin_px >= 0)
// on every view, views in parallel on up to num_threads threads (0: all cores). With
// auto_first_octave the octave is chosen from the images' size; `first_octave_used` says which.
std::vector<ViewFeatures> DetectViewFeatures(const std::vector<cv::Mat>& images, const std::vector<cv::Mat>& masks,
                                             const FeatureOptions& options, double contour_margin_px,
                                             int num_threads = 0, Progress* progress = nullptr,
                                             int* first_octave_used = nullptr);

struct MatchOptions {
  double ratio = 0.8;         // Lowe's ratio test (pass 2)
  // Pass 1's ratio test, stricter: a purer seed keeps the RANSAC short (its iterations grow
  // steeply with the outlier share); pass 2 recovers what it leaves.
  double coarse_ratio = 0.8;
  // Expected error of each given pose (the epipolar threshold is derived from them: see
  // EpipolarThresholdPx). Generous by design: they bound, not estimate, the error.
  double expected_rotation_error_deg = 3.0;
  double expected_translation_error_m = 0.015;
  double min_scene_depth_m = 0.15;        // nearest scene depth used in that bound
  double ransac_threshold_px = 2.0;       // essential-matrix RANSAC inlier threshold
  double ransac_confidence = 0.999;
  int min_matches_per_pair = 12;          // pairs with fewer verified matches are dropped
  // Pair selection (SelectViewPairs). Pairs whose viewing directions differ by more than this
  // are not matched (features rarely survive such viewpoint changes).
  double max_pair_angle_deg = 70.0;
  // Fraction of each view's image that must fall into the other's at the scene depth the given
  // poses imply (the point their optical axes converge on); 0 disables the test.
  double min_pair_overlap = 0.2;
  // Each view is matched with at most this many others, the closest in viewing direction (a
  // pair is kept when either of its views picks it; 0: no limit). Tracks chain through the
  // neighbours, so wider pairs add time but little information.
  int max_pairs_per_view = 10;
  // Pass 1 uses the strongest keypoints of each view, at most this many.
  int coarse_features = 1000;
  // Pass 2 (guided): distance to the epipolar line of pass 1's essential matrix (px); 0 skips it.
  double guided_threshold_px = 3.0;

  bool Check(std::string* why = nullptr) const;
};

// Epipolar distance threshold (pixels) used for a pair of views under the given poses:
// 2 x (f * (2 rotation error + 2 translation error / min depth)) + 3 px.
double EpipolarThresholdPx(const MatchOptions& options, double focal_px);

struct ViewPair {
  int view_a = 0;
  int view_b = 0;
  double angle_deg = 0.0;  // between the viewing directions
  double overlap = 1.0;    // smaller of the two image fractions that the other view sees
};

// The pairs worth matching according to the given poses (see MatchOptions), sorted by view.
std::vector<ViewPair> SelectViewPairs(const std::vector<Camera>& given_cameras, const MatchOptions& options);

struct PairMatches {
  int view_a = 0;
  int view_b = 0;
  std::vector<std::pair<int, int>> matches;  // (keypoint in a, keypoint in b), verified
  int putative = 0;       // pass 1: after the ratio test (mutual best)
  int after_epipolar = 0; // pass 1: after the given-pose epipolar check
  int after_ransac = 0;   // pass 1: after the essential-matrix RANSAC
  int guided = 0;         // pass 2: mutual best near the epipolar lines (0 when skipped)
  int verified = 0;       // kept (matches.size(), which summaries empty)
  // Pass 1 found too few verified matches among the strongest keypoints: pass 2 was guided by
  // the given poses' epipolar lines (their generous band) instead.
  bool guided_by_given_poses = false;
};

// Matches the given pairs (views in parallel on up to num_threads threads, 0: all cores) and
// verifies the matches. Pairs with fewer than min_matches_per_pair verified matches are left
// out of the result.
std::vector<PairMatches> MatchViewPairs(const std::vector<ViewFeatures>& features,
                                        const std::vector<Camera>& given_cameras,
                                        const std::vector<ViewPair>& pairs, const MatchOptions& options,
                                        int num_threads = 0, Progress* progress = nullptr);

// SelectViewPairs then MatchViewPairs.
std::vector<PairMatches> MatchOverlappingPairs(const std::vector<ViewFeatures>& features,
                                               const std::vector<Camera>& given_cameras,
                                               const MatchOptions& options, int num_threads = 0);

}  // namespace fvg
