#include "fvg/calib/features.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/flann.hpp>
#include <opencv2/imgproc.hpp>

#include "fvg/core/error.h"

namespace fvg {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// Distance (normalised-plane units) of x_b from the epipolar line of x_a, both normalised,
// with E = [t]x R for b_from_a; symmetric (mean of both directions).
double EpipolarDistance(const Eigen::Matrix3d& essential, const Eigen::Vector2d& a,
                        const Eigen::Vector2d& b) {
  const Eigen::Vector3d ha(a.x(), a.y(), 1.0), hb(b.x(), b.y(), 1.0);
  const Eigen::Vector3d line_b = essential * ha;
  const Eigen::Vector3d line_a = essential.transpose() * hb;
  const double value = hb.dot(line_b);
  const double db = std::abs(value) / std::max(1e-12, line_b.head<2>().norm());
  const double da = std::abs(value) / std::max(1e-12, line_a.head<2>().norm());
  return 0.5 * (da + db);
}

// Nearest-neighbour search structure over one view's descriptors, built once per view.
class DescriptorIndex {
 public:
  explicit DescriptorIndex(const ViewFeatures& features) : binary_(features.descriptors.depth() == CV_8U) {
    if (binary_) {
      matcher_ = cv::makePtr<cv::BFMatcher>(cv::NORM_HAMMING);
    } else {
      // Kd-tree search: brute force on 3000 x 3000 SIFT descriptors is too slow for 78 pairs.
      matcher_ = cv::makePtr<cv::FlannBasedMatcher>(cv::makePtr<cv::flann::KDTreeIndexParams>(4),
                                                    cv::makePtr<cv::flann::SearchParams>(32));
    }
    if (features.size() >= 2) {
      matcher_->add(std::vector<cv::Mat>{features.descriptors});
      matcher_->train();
    }
  }
  // For every query row: its best train index when it passes the ratio test, else -1.
  std::vector<int> BestMatches(const cv::Mat& query, double ratio) const {
    std::vector<int> best(query.rows, -1);
    if (matcher_->empty() || query.rows == 0) return best;
    std::vector<std::vector<cv::DMatch>> knn;
    matcher_->knnMatch(query, knn, 2);
    for (const auto& m : knn) {
      if (m.size() >= 2 && m[0].distance < ratio * m[1].distance) best[m[0].queryIdx] = m[0].trainIdx;
    }
    return best;
  }

 private:
  bool binary_;
  cv::Ptr<cv::DescriptorMatcher> matcher_;
};

// Mutual-best matches that pass the ratio test both ways.
std::vector<std::pair<int, int>> RatioMatches(const ViewFeatures& a, const DescriptorIndex& index_a,
                                              const ViewFeatures& b, const DescriptorIndex& index_b,
                                              double ratio) {
  std::vector<std::pair<int, int>> out;
  if (a.size() < 2 || b.size() < 2) return out;
  const std::vector<int> ab = index_b.BestMatches(a.descriptors, ratio);
  const std::vector<int> ba = index_a.BestMatches(b.descriptors, ratio);
  for (std::size_t ia = 0; ia < ab.size(); ++ia) {
    if (ab[ia] >= 0 && ba[ab[ia]] == static_cast<int>(ia)) out.emplace_back(static_cast<int>(ia), ab[ia]);
  }
  return out;
}

}  // namespace

FeatureDetector ParseFeatureDetector(const std::string& name) {
  if (name == "sift") return FeatureDetector::kSift;
  if (name == "orb") return FeatureDetector::kOrb;
  throw Error("unknown feature detector '" + name + "' (expected sift or orb)");
}

std::string FeatureDetectorName(FeatureDetector detector) {
  return detector == FeatureDetector::kSift ? "sift" : "orb";
}

bool FeatureOptions::Check(std::string* why) const {
  if (max_features_per_view < 10) {
    if (why) *why = "max_features_per_view must be >= 10";
    return false;
  }
  if (!(sift_contrast_threshold > 0)) {
    if (why) *why = "sift_contrast_threshold must be > 0";
    return false;
  }
  return true;
}

bool MatchOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(ratio > 0 && ratio <= 1)) return fail("ratio must be in (0, 1]");
  if (!(expected_rotation_error_deg >= 0)) return fail("expected_rotation_error_deg must be >= 0");
  if (!(expected_translation_error_m >= 0)) return fail("expected_translation_error_m must be >= 0");
  if (!(min_scene_depth_m > 0)) return fail("min_scene_depth_m must be > 0");
  if (!(ransac_threshold_px > 0)) return fail("ransac_threshold_px must be > 0");
  if (!(ransac_confidence > 0 && ransac_confidence < 1)) return fail("ransac_confidence must be in (0, 1)");
  if (min_matches_per_pair < 5) return fail("min_matches_per_pair must be >= 5");
  if (!(max_pair_angle_deg > 0)) return fail("max_pair_angle_deg must be > 0");
  return true;
}

double EpipolarThresholdPx(const MatchOptions& options, double focal_px) {
  const double rotation = options.expected_rotation_error_deg * kPi / 180.0;
  const double shift = options.expected_translation_error_m / options.min_scene_depth_m;
  return 2.0 * focal_px * (2.0 * rotation + 2.0 * shift) + 3.0;
}

ViewFeatures DetectFeatures(const cv::Mat& image, const FeatureOptions& options) {
  std::string why;
  Require(options.Check(&why), "feature options: ", why);
  Require(!image.empty(), "feature detection: empty image");
  cv::Mat grey;
  if (image.channels() == 3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else if (image.channels() == 4) {
    cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY);
  } else {
    grey = image;
  }
  if (grey.depth() != CV_8U) grey.convertTo(grey, CV_8U);

  cv::Ptr<cv::Feature2D> detector;
  if (options.detector == FeatureDetector::kSift) {
    detector = cv::SIFT::create(options.max_features_per_view, 3, options.sift_contrast_threshold);
  } else {
    detector = cv::ORB::create(options.max_features_per_view);
  }
  std::vector<cv::KeyPoint> keypoints;
  ViewFeatures features;
  detector->detectAndCompute(grey, cv::noArray(), keypoints, features.descriptors);
  features.keypoints.reserve(keypoints.size());
  // OpenCV keypoints use the same convention as fvg: (0, 0) is the centre of the first pixel.
  for (const cv::KeyPoint& k : keypoints) {
    features.keypoints.emplace_back(k.pt.x, k.pt.y);
    features.sizes.push_back(k.size);
    features.angles.push_back(k.angle);
  }
  return features;
}

int RemoveFeaturesNearContour(const cv::Mat& mask, double margin_px, ViewFeatures* features) {
  if (mask.empty() || features->size() == 0) return 0;
  Require(mask.type() == CV_8UC1, "RemoveFeaturesNearContour: mask must be CV_8UC1");
  cv::Mat binary = mask != 0;
  cv::Mat eroded;
  cv::erode(binary, eroded, cv::Mat());
  const cv::Mat contour = binary & ~eroded;  // the object's boundary pixels
  cv::Mat distance;
  cv::distanceTransform(~contour, distance, cv::DIST_L2, 3);
  std::vector<int> keep;
  for (std::size_t k = 0; k < features->size(); ++k) {
    const int u = std::clamp(static_cast<int>(std::lround(features->keypoints[k].x())), 0, mask.cols - 1);
    const int v = std::clamp(static_cast<int>(std::lround(features->keypoints[k].y())), 0, mask.rows - 1);
    const double size = k < features->sizes.size() ? features->sizes[k] : 0.0;
    if (distance.at<float>(v, u) > 0.5 * size + margin_px) keep.push_back(static_cast<int>(k));
  }
  const int dropped = static_cast<int>(features->size() - keep.size());
  if (dropped == 0) return 0;
  ViewFeatures kept;
  kept.descriptors = cv::Mat(static_cast<int>(keep.size()), features->descriptors.cols, features->descriptors.type());
  for (std::size_t j = 0; j < keep.size(); ++j) {
    kept.keypoints.push_back(features->keypoints[keep[j]]);
    if (!features->sizes.empty()) kept.sizes.push_back(features->sizes[keep[j]]);
    if (!features->angles.empty()) kept.angles.push_back(features->angles[keep[j]]);
    features->descriptors.row(keep[j]).copyTo(kept.descriptors.row(static_cast<int>(j)));
  }
  *features = std::move(kept);
  return dropped;
}

std::vector<PairMatches> MatchAllPairs(const std::vector<ViewFeatures>& features,
                                       const std::vector<Camera>& given_cameras,
                                       const MatchOptions& options) {
  std::string why;
  Require(options.Check(&why), "match options: ", why);
  Require(features.size() == given_cameras.size(), "matching: one feature set per camera is required");
  const int n = static_cast<int>(features.size());
  std::vector<PairMatches> result;

  // Normalised coordinates of every keypoint (undistorted), once per view.
  std::vector<std::vector<Eigen::Vector2d>> normalized(n);
  for (int i = 0; i < n; ++i) {
    normalized[i].reserve(features[i].size());
    for (const auto& k : features[i].keypoints) {
      normalized[i].push_back(given_cameras[i].intrinsics.NormalizedFromImage(k));
    }
  }

  std::vector<DescriptorIndex> indices;
  indices.reserve(n);
  for (int i = 0; i < n; ++i) indices.emplace_back(features[i]);

  const double max_pair_angle = options.max_pair_angle_deg * kPi / 180.0;
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      const Camera& ca = given_cameras[a];
      const Camera& cb = given_cameras[b];
      const double axis_angle = std::acos(std::clamp(ca.OpticalAxis().dot(cb.OpticalAxis()), -1.0, 1.0));
      if (axis_angle > max_pair_angle) continue;
      PairMatches pair;
      pair.view_a = a;
      pair.view_b = b;
      const auto putative = RatioMatches(features[a], indices[a], features[b], indices[b], options.ratio);
      pair.putative = static_cast<int>(putative.size());
      if (pair.putative < options.min_matches_per_pair) continue;

      // Given-pose epipolar check: E for b_from_a.
      const Rigid3d b_from_a = cb.cam_from_world * ca.cam_from_world.Inverse();
      const Eigen::Matrix3d essential = Skew(b_from_a.translation) * b_from_a.RotationMatrix();
      const double focal = 0.25 * (ca.intrinsics.fx + ca.intrinsics.fy + cb.intrinsics.fx + cb.intrinsics.fy);
      const double threshold = EpipolarThresholdPx(options, focal) / focal;
      std::vector<std::pair<int, int>> kept;
      for (const auto& [ia, ib] : putative) {
        if (EpipolarDistance(essential, normalized[a][ia], normalized[b][ib]) <= threshold) {
          kept.emplace_back(ia, ib);
        }
      }
      pair.after_epipolar = static_cast<int>(kept.size());
      if (pair.after_epipolar < options.min_matches_per_pair) continue;

      // Tight check that does not trust the poses: RANSAC essential matrix (five-point).
      std::vector<cv::Point2d> pa, pb;
      pa.reserve(kept.size());
      pb.reserve(kept.size());
      for (const auto& [ia, ib] : kept) {
        pa.emplace_back(normalized[a][ia].x(), normalized[a][ia].y());
        pb.emplace_back(normalized[b][ib].x(), normalized[b][ib].y());
      }
      cv::Mat inliers;
      const cv::Mat E = cv::findEssentialMat(pa, pb, cv::Mat::eye(3, 3, CV_64F), cv::RANSAC,
                                             options.ransac_confidence,
                                             options.ransac_threshold_px / focal, inliers);
      if (E.empty() || inliers.empty()) continue;
      for (std::size_t k = 0; k < kept.size(); ++k) {
        if (inliers.at<unsigned char>(static_cast<int>(k))) pair.matches.push_back(kept[k]);
      }
      pair.after_ransac = static_cast<int>(pair.matches.size());
      if (pair.after_ransac < options.min_matches_per_pair) continue;
      result.push_back(std::move(pair));
    }
  }
  return result;
}

}  // namespace fvg
