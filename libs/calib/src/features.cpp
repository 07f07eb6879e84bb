#include "fvg/calib/features.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <numbers>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <numeric>
#include <optional>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/hal/hal.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "fvg/core/progress.h"
#include "fvg/core/error.h"
#include "parallel.h"

namespace fvg {
namespace {

using calib_internal::ParallelFor;

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// Distance (normalised-plane units) of x_b from the epipolar line of x_a, both normalised,
// with E = [t]x R for b_from_a; symmetric (mean of both directions).
double EpipolarDistance(const Eigen::Matrix3d& essential, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector3d ha(a.x(), a.y(), 1.0), hb(b.x(), b.y(), 1.0);
  const Eigen::Vector3d line_b = essential * ha;
  const Eigen::Vector3d line_a = essential.transpose() * hb;
  const double value = hb.dot(line_b);
  const double db = std::abs(value) / std::max(1e-12, line_b.head<2>().norm());
  const double da = std::abs(value) / std::max(1e-12, line_a.head<2>().norm());
  return 0.5 * (da + db);
}

double DescriptorDistance(const cv::Mat& a, int ia, const cv::Mat& b, int ib) {
  if (a.depth() == CV_8U) {
    return cv::hal::normHamming(a.ptr<uchar>(ia), b.ptr<uchar>(ib), a.cols);
  }
  return std::sqrt(cv::hal::normL2Sqr_(a.ptr<float>(ia), b.ptr<float>(ib), a.cols));  // SIMD
}

struct Candidate {
  int a = 0;
  int b = 0;
  double distance = 0.0;
};

// Descriptor distances of a pair: the strongest keypoints of both views all against all (one
// SIMD batch, shared by both passes), the others computed when asked for.
// Keeps the smallest and second-smallest distance seen so far and the index of the smallest
// (the two numbers Lowe's ratio test compares).
template <typename T>
void KeepTwoBest(T d, int index, T* best, T* second, int* arg) {
  if (d < *best) {
    *second = *best;
    *best = d;
    *arg = index;
  } else if (d < *second) {
    *second = d;
  }
}

class PairDistances {
 public:
  PairDistances(const ViewFeatures& a, const ViewFeatures& b, int count_a, int count_b)
      : a_(a.descriptors), b_(b.descriptors), count_a_(count_a), count_b_(count_b) {
    if (count_a > 0 && count_b > 0) {
      cv::batchDistance(a_.rowRange(0, count_a), b_.rowRange(0, count_b), table_, CV_32F, cv::noArray(),
                        a_.depth() == CV_8U ? cv::NORM_HAMMING : cv::NORM_L2);
    }
  }
  double operator()(int ia, int ib) const {
    if (ia < count_a_ && ib < count_b_) return table_.at<float>(ia, ib);
    return DescriptorDistance(a_, ia, b_, ib);
  }
  // Pass 1: mutual best matches among the strongest keypoints that pass the ratio test both ways.
  std::vector<Candidate> RatioMatches(double ratio) const {
    std::vector<Candidate> out;
    if (count_a_ < 2 || count_b_ < 2) return out;
    constexpr float kInf = std::numeric_limits<float>::infinity();
    std::vector<float> best_b(count_b_, kInf), second_b(count_b_, kInf);
    std::vector<int> match_b(count_b_, -1);
    std::vector<int> match_a(count_a_, -1);
    for (int ia = 0; ia < count_a_; ++ia) {
      const float* row = table_.ptr<float>(ia);
      float best = kInf, second = kInf;
      int arg = -1;
      for (int ib = 0; ib < count_b_; ++ib) {
        const float d = row[ib];
        KeepTwoBest(d, ib, &best, &second, &arg);
        KeepTwoBest(d, ia, &best_b[ib], &second_b[ib], &match_b[ib]);
      }
      if (best < ratio * second) match_a[ia] = arg;
    }
    for (int ia = 0; ia < count_a_; ++ia) {
      const int ib = match_a[ia];
      if (ib < 0 || match_b[ib] != ia || !(best_b[ib] < ratio * second_b[ib])) continue;
      out.push_back({ia, ib, best_b[ib]});
    }
    return out;
  }

 private:
  const cv::Mat& a_;
  const cv::Mat& b_;
  int count_a_, count_b_;
  cv::Mat table_;
};

// Keypoints of one view bucketed on a grid of the undistorted image (pseudo-pixels f * x + c of
// the normalised coordinates), to find those near a line quickly.
class KeypointGrid {
 public:
  KeypointGrid(const std::vector<Eigen::Vector2d>& undistorted, double cell) : points_(&undistorted), cell_(cell) {
    min_ = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
    max_ = -min_;
    for (const auto& p : undistorted) {
      min_ = min_.cwiseMin(p);
      max_ = max_.cwiseMax(p);
    }
    if (undistorted.empty()) return;
    cols_ = static_cast<int>((max_.x() - min_.x()) / cell_) + 1;
    rows_ = static_cast<int>((max_.y() - min_.y()) / cell_) + 1;
    start_.assign(static_cast<std::size_t>(cols_) * rows_ + 1, 0);
    std::vector<int> cell_of(undistorted.size());
    for (std::size_t k = 0; k < undistorted.size(); ++k) {
      cell_of[k] = Cell(undistorted[k]);
      ++start_[cell_of[k] + 1];
    }
    std::partial_sum(start_.begin(), start_.end(), start_.begin());
    items_.resize(undistorted.size());
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (std::size_t k = 0; k < undistorted.size(); ++k) items_[fill[cell_of[k]]++] = static_cast<int>(k);
  }

  // Calls visit(k) for every keypoint k within `distance` of the line l.x * u + l.y * v + l.z = 0
  // (u, v in pseudo-pixels; (l.x, l.y) need not be normalised): column by column of the grid
  // (row by row for steep lines), only the cells the band crosses.
  template <typename Visit>
  void NearLine(Eigen::Vector3d line, double distance, const Visit& visit) const {
    if (items_.empty()) return;
    const double norm = line.head<2>().norm();
    if (!(norm > 0)) return;
    line /= norm;
    // Walk along the axis the line is closer to: axis 0 = columns (x), the band's extent in y.
    const int along = std::abs(line.y()) >= std::abs(line.x()) ? 0 : 1;
    const int across = 1 - along;
    const int count_along = along == 0 ? cols_ : rows_;
    const int count_across = along == 0 ? rows_ : cols_;
    const double slope = -line[along] / line[across];        // d(across) / d(along)
    const double half_band = distance / std::abs(line[across]);
    for (int i = 0; i < count_along; ++i) {
      const double a0 = min_[along] + i * cell_, a1 = a0 + cell_;
      const double c0 = (-line.z() - line[along] * a0) / line[across];
      const double c1 = c0 + slope * cell_;
      const double lo = std::min(c0, c1) - half_band, hi = std::max(c0, c1) + half_band;
      const int first = std::max(0, static_cast<int>(std::floor((lo - min_[across]) / cell_)));
      const int last = std::min(count_across - 1, static_cast<int>(std::floor((hi - min_[across]) / cell_)));
      (void)a1;
      for (int j = first; j <= last; ++j) {
        const int c = along == 0 ? j * cols_ + i : i * cols_ + j;
        for (int m = start_[c]; m < start_[c + 1]; ++m) {
          const int k = items_[m];
          const Eigen::Vector2d& q = (*points_)[k];
          if (std::abs(line.x() * q.x() + line.y() * q.y() + line.z()) <= distance) visit(k);
        }
      }
    }
  }
  int cells() const { return cols_ * rows_; }

 private:
  int Cell(const Eigen::Vector2d& p) const {
    const int x = std::clamp(static_cast<int>((p.x() - min_.x()) / cell_), 0, cols_ - 1);
    const int y = std::clamp(static_cast<int>((p.y() - min_.y()) / cell_), 0, rows_ - 1);
    return y * cols_ + x;
  }
  const std::vector<Eigen::Vector2d>* points_;
  double cell_;
  Eigen::Vector2d min_, max_;
  int cols_ = 0, rows_ = 0;
  std::vector<int> start_, items_;
};

// Everything matching needs about one view, computed once.
struct ViewGeometry {
  std::vector<Eigen::Vector2d> normalized;  // undistorted normalised coordinates
  std::vector<Eigen::Vector2d> pseudo;      // f * normalized + c (undistorted pseudo-pixels)
  Eigen::Matrix3d pseudo_from_normalized = Eigen::Matrix3d::Identity();
  double focal = 1.0;
};

// Pass 2: for every keypoint of a, the keypoints of b within `threshold_px` of its epipolar line
// (E maps normalised a to lines in normalised b); best and second best by descriptor distance,
// ratio test both ways, mutual best, distance at most max_distance.
std::vector<Candidate> GuidedMatches(const ViewFeatures& fa, const ViewGeometry& ga, const ViewFeatures& fb,
                                     const ViewGeometry& gb, const KeypointGrid& grid_b, const PairDistances& distance,
                                     const Eigen::Matrix3d& essential, double threshold_px, double ratio,
                                     double max_distance) {
  const int na = static_cast<int>(fa.size()), nb = static_cast<int>(fb.size());
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> best_a(na, kInf), second_a(na, kInf), best_b(nb, kInf), second_b(nb, kInf);
  std::vector<int> match_a(na, -1), match_b(nb, -1);
  // Lines in b's pseudo-pixels: l' = K_b^-T (E x_a).
  const Eigen::Matrix3d line_from_a = gb.pseudo_from_normalized.inverse().transpose() * essential;
  for (int ia = 0; ia < na; ++ia) {
    const Eigen::Vector3d line = line_from_a * Eigen::Vector3d(ga.normalized[ia].x(), ga.normalized[ia].y(), 1.0);
    grid_b.NearLine(line, threshold_px, [&](int ib) {
      const double d = distance(ia, ib);
      KeepTwoBest(d, ib, &best_a[ia], &second_a[ia], &match_a[ia]);
      KeepTwoBest(d, ia, &best_b[ib], &second_b[ib], &match_b[ib]);
    });
  }
  std::vector<Candidate> out;
  for (int ia = 0; ia < na; ++ia) {
    const int ib = match_a[ia];
    if (ib < 0 || match_b[ib] != ia || best_a[ia] > max_distance) continue;
    if (!(best_a[ia] < ratio * second_a[ia]) || !(best_b[ib] < ratio * second_b[ib])) continue;
    out.push_back({ia, ib, best_a[ia]});
  }
  return out;
}

// RANSAC essential matrix on the candidates; returns the inliers (and E) or nothing.
std::vector<Candidate> RansacInliers(const std::vector<Candidate>& candidates, const ViewGeometry& ga,
                                     const ViewGeometry& gb, const MatchOptions& options, double focal,
                                     Eigen::Matrix3d* essential) {
  std::vector<Candidate> inliers;
  if (static_cast<int>(candidates.size()) < std::max(5, options.min_matches_per_pair)) return inliers;
  std::vector<cv::Point2d> pa, pb;
  pa.reserve(candidates.size());
  pb.reserve(candidates.size());
  for (const Candidate& c : candidates) {
    pa.emplace_back(ga.normalized[c.a].x(), ga.normalized[c.a].y());
    pb.emplace_back(gb.normalized[c.b].x(), gb.normalized[c.b].y());
  }
  cv::Mat mask;
  cv::Mat E = cv::findEssentialMat(pa, pb, cv::Mat::eye(3, 3, CV_64F), cv::RANSAC, options.ransac_confidence,
                                   options.ransac_threshold_px / focal, mask);
  if (E.empty() || mask.empty() || E.rows < 3) return inliers;
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    if (mask.at<unsigned char>(static_cast<int>(k))) inliers.push_back(candidates[k]);
  }
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) (*essential)(r, c) = E.at<double>(r, c);
  return inliers;
}

PairMatches MatchPair(const ViewFeatures& fa, const ViewGeometry& ga, const ViewFeatures& fb,
                      const ViewGeometry& gb, const KeypointGrid& grid_b, const Camera& ca, const Camera& cb,
                      const MatchOptions& options) {
  PairMatches pair;
  const double focal = 0.5 * (ga.focal + gb.focal);
  // Given-pose epipolar geometry: E for b_from_a, and its generous threshold.
  const Rigid3d b_from_a = cb.cam_from_world * ca.cam_from_world.Inverse();
  const Eigen::Matrix3d prior_essential = Skew(b_from_a.translation) * b_from_a.RotationMatrix();
  const double prior_threshold = EpipolarThresholdPx(options, focal) / focal;

  const int count_a = std::min<int>(static_cast<int>(fa.size()), options.coarse_features);
  const int count_b = std::min<int>(static_cast<int>(fb.size()), options.coarse_features);
  std::vector<Candidate> putative;
  std::optional<PairDistances> distances;
  distances.emplace(fa, fb, count_a, count_b);
  putative = distances->RatioMatches(options.coarse_ratio);
  pair.putative = static_cast<int>(putative.size());
  std::vector<Candidate> kept;
  for (const Candidate& c : putative) {
    if (EpipolarDistance(prior_essential, ga.normalized[c.a], gb.normalized[c.b]) <= prior_threshold) kept.push_back(c);
  }
  pair.after_epipolar = static_cast<int>(kept.size());
  Eigen::Matrix3d essential = prior_essential;
  std::vector<Candidate> verified;
  verified = RansacInliers(kept, ga, gb, options, focal, &essential);
  pair.after_ransac = static_cast<int>(verified.size());
  const bool coarse_ok = pair.after_ransac >= options.min_matches_per_pair;
  const bool subset = count_a < static_cast<int>(fa.size()) || count_b < static_cast<int>(fb.size());
  if (options.guided_threshold_px > 0 || (!coarse_ok && subset)) {
    // Guided by the verified epipolar geometry, or (pass 1 failed on a subset) by the given
    // poses' with their generous band.
    double max_distance = std::numeric_limits<double>::infinity();
    if (coarse_ok) {
      std::vector<double> distances;
      for (const Candidate& c : verified) distances.push_back(c.distance);
      std::sort(distances.begin(), distances.end());
      max_distance = distances[std::min(distances.size() - 1, static_cast<std::size_t>(0.95 * distances.size()))];
    }
    const Eigen::Matrix3d& guide = coarse_ok ? essential : prior_essential;
    const double threshold_px = coarse_ok ? options.guided_threshold_px : prior_threshold * focal;
    std::vector<Candidate> guided;
    guided = GuidedMatches(fa, ga, fb, gb, grid_b, *distances, guide, threshold_px, options.ratio, max_distance);
    pair.guided = static_cast<int>(guided.size());
    pair.guided_by_given_poses = !coarse_ok;
    if (pair.guided > pair.after_ransac) {
      Eigen::Matrix3d refit = essential;
      std::vector<Candidate> final_inliers = RansacInliers(guided, ga, gb, options, focal, &refit);
      if (final_inliers.size() > verified.size()) verified = std::move(final_inliers);
    }
  }
  if (static_cast<int>(verified.size()) < options.min_matches_per_pair) verified.clear();
  pair.verified = static_cast<int>(verified.size());
  pair.matches.reserve(verified.size());
  for (const Candidate& c : verified) pair.matches.emplace_back(c.a, c.b);
  return pair;
}

// The point closest to every optical axis (least squares): where the cameras of an
// object-centred capture converge. False when the axes are (nearly) parallel.
bool ConvergencePoint(const std::vector<Camera>& cameras, Eigen::Vector3d* point) {
  if (cameras.size() < 2) return false;
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const Camera& c : cameras) {
    const Eigen::Vector3d axis = c.OpticalAxis();
    const Eigen::Matrix3d project = Eigen::Matrix3d::Identity() - axis * axis.transpose();
    A += project;
    b += project * c.Center();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(A);
  // Every direction needs some spread of the axes (0.02 * n ~ 8 degrees of spread).
  if (!(eig.eigenvalues()(0) > 0.02 * static_cast<double>(cameras.size()))) return false;
  *point = A.ldlt().solve(b);
  return point->allFinite();
}

// Fraction of a grid of a's pixels, placed at depth `depth` in a, that b sees in its image.
double VisibleFraction(const Camera& a, double depth, const Camera& b) {
  constexpr int kCols = 8, kRows = 6;
  int inside = 0;
  const Rigid3d world_from_a = a.cam_from_world.Inverse();
  for (int r = 0; r < kRows; ++r) {
    for (int c = 0; c < kCols; ++c) {
      const Eigen::Vector2d pixel((c + 0.5) * a.intrinsics.width / kCols - 0.5,
                                  (r + 0.5) * a.intrinsics.height / kRows - 0.5);
      const Eigen::Vector2d n = a.intrinsics.NormalizedFromImage(pixel);
      const Eigen::Vector3d x = world_from_a * Eigen::Vector3d(n.x() * depth, n.y() * depth, depth);
      const auto projected = b.ProjectWorld(x);
      if (projected && b.intrinsics.InImage(*projected)) ++inside;
    }
  }
  return static_cast<double>(inside) / (kCols * kRows);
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
  if (sift_first_octave != -1 && sift_first_octave != 0) {
    if (why) *why = "sift_first_octave must be -1 or 0";
    return false;
  }
  if (!(auto_octave_max_megapixels >= 0)) {
    if (why) *why = "auto_octave_max_megapixels must be >= 0";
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
  if (!(coarse_ratio > 0 && coarse_ratio <= 1)) return fail("coarse_ratio must be in (0, 1]");
  if (!(expected_rotation_error_deg >= 0)) return fail("expected_rotation_error_deg must be >= 0");
  if (!(expected_translation_error_m >= 0)) return fail("expected_translation_error_m must be >= 0");
  if (!(min_scene_depth_m > 0)) return fail("min_scene_depth_m must be > 0");
  if (!(ransac_threshold_px > 0)) return fail("ransac_threshold_px must be > 0");
  if (!(ransac_confidence > 0 && ransac_confidence < 1)) return fail("ransac_confidence must be in (0, 1)");
  if (min_matches_per_pair < 5) return fail("min_matches_per_pair must be >= 5");
  if (!(max_pair_angle_deg > 0)) return fail("max_pair_angle_deg must be > 0");
  if (!(min_pair_overlap >= 0 && min_pair_overlap <= 1)) return fail("min_pair_overlap must be in [0, 1]");
  if (max_pairs_per_view < 0) return fail("max_pairs_per_view must be >= 0 (0: no limit)");
  if (coarse_features < 10) return fail("coarse_features must be >= 10");
  if (!(guided_threshold_px >= 0)) return fail("guided_threshold_px must be >= 0 (0: no guided pass)");
  return true;
}

double EpipolarThresholdPx(const MatchOptions& options, double focal_px) {
  const double rotation = options.expected_rotation_error_deg * std::numbers::pi / 180.0;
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
  const bool sift = options.detector == FeatureDetector::kSift;
  if (sift) {
    detector = cv::SIFT::create(options.max_features_per_view, 3, options.sift_contrast_threshold);
  } else {
    detector = cv::ORB::create(options.max_features_per_view);
  }
  // OpenCV's SIFT always doubles its input (linear interpolation, pixel centres aligned) and
  // reports positions as doubled-image coordinates / 2, which puts every keypoint 0.25 px right
  // of and below its true place in the image it was given. Starting at octave 0 = giving it
  // the image halved by area averaging; its internal doubling then restores this image's
  // sampling and the reported half-image coordinates times 2 are exact.
  const bool halved = sift && options.sift_first_octave == 0;
  cv::Mat input = grey;
  if (halved) cv::resize(grey, input, cv::Size((grey.cols + 1) / 2, (grey.rows + 1) / 2), 0, 0, cv::INTER_AREA);
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  detector->detectAndCompute(input, cv::noArray(), keypoints, descriptors);
  std::vector<int> order(keypoints.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int x, int y) { return keypoints[x].response > keypoints[y].response; });
  const double scale = halved ? 2.0 : 1.0;
  const double offset = sift && !halved ? -0.25 : 0.0;
  ViewFeatures features;
  features.keypoints.reserve(keypoints.size());
  features.descriptors.create(static_cast<int>(keypoints.size()), descriptors.cols, descriptors.type());
  for (std::size_t j = 0; j < order.size(); ++j) {
    const cv::KeyPoint& k = keypoints[order[j]];
    features.keypoints.emplace_back(scale * k.pt.x + offset, scale * k.pt.y + offset);
    features.sizes.push_back(static_cast<float>(scale * k.size));
    features.angles.push_back(k.angle);
    descriptors.row(order[j]).copyTo(features.descriptors.row(static_cast<int>(j)));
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

std::vector<ViewFeatures> DetectViewFeatures(const std::vector<cv::Mat>& images, const std::vector<cv::Mat>& masks,
                                             const FeatureOptions& options, double contour_margin_px,
                                             int num_threads, Progress* progress, int* first_octave_used) {
  std::string why;
  Require(options.Check(&why), "feature options: ", why);
  Require(masks.empty() || masks.size() == images.size(), "features: the masks must be none or one per image");
  FeatureOptions chosen = options;
  if (options.auto_first_octave) {
    double pixels = 0.0;
    for (const cv::Mat& image : images) pixels += static_cast<double>(image.total());
    chosen.sift_first_octave = pixels <= options.auto_octave_max_megapixels * 1e6 ? -1 : 0;
  }
  if (first_octave_used) *first_octave_used = chosen.sift_first_octave;
  std::vector<ViewFeatures> features(images.size());
  ParallelFor(images.size(), num_threads, [&](std::size_t i) {
    features[i] = DetectFeatures(images[i], chosen);
    if (!masks.empty() && !masks[i].empty() && contour_margin_px >= 0) {
      RemoveFeaturesNearContour(masks[i], contour_margin_px, &features[i]);
    }
    if (progress) progress->Add();
  });
  return features;
}

std::vector<ViewPair> SelectViewPairs(const std::vector<Camera>& given_cameras, const MatchOptions& options) {
  std::string why;
  Require(options.Check(&why), "match options: ", why);
  const int n = static_cast<int>(given_cameras.size());
  Eigen::Vector3d target;
  const bool converge = ConvergencePoint(given_cameras, &target);
  std::vector<double> depth(n, 0.0);
  std::vector<Eigen::Vector3d> direction(n);
  for (int i = 0; i < n; ++i) {
    direction[i] = given_cameras[i].OpticalAxis();
    if (!converge) continue;
    const double d = given_cameras[i].Depth(target);
    // A view that does not face the convergence point keeps its optical axis and no depth.
    if (d > 0) {
      depth[i] = d;
      direction[i] = (target - given_cameras[i].Center()).normalized();
    }
  }
  const double max_angle = options.max_pair_angle_deg * std::numbers::pi / 180.0;
  std::vector<ViewPair> candidates;
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      ViewPair pair;
      pair.view_a = a;
      pair.view_b = b;
      const double angle = std::acos(std::clamp(direction[a].dot(direction[b]), -1.0, 1.0));
      pair.angle_deg = angle * 180.0 / std::numbers::pi;
      if (angle > max_angle) continue;
      if (options.min_pair_overlap > 0 && (depth[a] > 0 || depth[b] > 0)) {
        // From each view that faces the convergence point (one that does not has no scene depth).
        pair.overlap = 1.0;
        if (depth[a] > 0) pair.overlap = std::min(pair.overlap, VisibleFraction(given_cameras[a], depth[a], given_cameras[b]));
        if (depth[b] > 0) pair.overlap = std::min(pair.overlap, VisibleFraction(given_cameras[b], depth[b], given_cameras[a]));
        if (pair.overlap < options.min_pair_overlap) continue;
      }
      candidates.push_back(pair);
    }
  }
  if (options.max_pairs_per_view <= 0) return candidates;
  // Each view picks its closest partners; a pair stays when either view picked it.
  std::vector<std::vector<int>> partners(n);
  for (int k = 0; k < static_cast<int>(candidates.size()); ++k) {
    partners[candidates[k].view_a].push_back(k);
    partners[candidates[k].view_b].push_back(k);
  }
  std::vector<bool> keep(candidates.size(), false);
  for (int i = 0; i < n; ++i) {
    auto& list = partners[i];
    std::sort(list.begin(), list.end(), [&](int x, int y) {
      return candidates[x].angle_deg < candidates[y].angle_deg ||
             (candidates[x].angle_deg == candidates[y].angle_deg && x < y);
    });
    for (int j = 0; j < std::min<int>(options.max_pairs_per_view, static_cast<int>(list.size())); ++j) keep[list[j]] = true;
  }
  std::vector<ViewPair> selected;
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    if (keep[k]) selected.push_back(candidates[k]);
  }
  return selected;
}

std::vector<PairMatches> MatchViewPairs(const std::vector<ViewFeatures>& features,
                                        const std::vector<Camera>& given_cameras,
                                        const std::vector<ViewPair>& pairs, const MatchOptions& options,
                                        int num_threads, Progress* progress) {
  std::string why;
  Require(options.Check(&why), "match options: ", why);
  Require(features.size() == given_cameras.size(), "matching: one feature set per camera is required");
  const int n = static_cast<int>(features.size());
  for (const ViewPair& p : pairs) {
    Require(p.view_a >= 0 && p.view_b >= 0 && p.view_a < n && p.view_b < n && p.view_a != p.view_b,
            "matching: a pair names a view that does not exist");
  }
  // Per view, once: undistorted coordinates and the keypoint grid.
  std::vector<ViewGeometry> geometry(n);
  std::vector<std::unique_ptr<KeypointGrid>> grids(n);
  ParallelFor(static_cast<std::size_t>(n), num_threads, [&](std::size_t i) {
    const CameraIntrinsics& k = given_cameras[i].intrinsics;
    ViewGeometry& g = geometry[i];
    g.focal = 0.5 * (k.fx + k.fy);
    g.pseudo_from_normalized << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1;
    g.normalized.reserve(features[i].size());
    for (const auto& p : features[i].keypoints) {
      g.normalized.push_back(k.NormalizedFromImage(p));
      g.pseudo.emplace_back(k.fx * g.normalized.back().x() + k.cx, k.fy * g.normalized.back().y() + k.cy);
    }
    grids[i] = std::make_unique<KeypointGrid>(g.pseudo, 16.0);
  });
  std::vector<PairMatches> matched(pairs.size());
  ParallelFor(pairs.size(), num_threads, [&](std::size_t k) {
    const int a = pairs[k].view_a, b = pairs[k].view_b;
    matched[k] = MatchPair(features[a], geometry[a], features[b], geometry[b], *grids[b], given_cameras[a],
                           given_cameras[b], options);
    matched[k].view_a = a;
    matched[k].view_b = b;
    if (progress) progress->Add();
  });
  std::vector<PairMatches> result;
  for (PairMatches& m : matched) {
    if (!m.matches.empty()) result.push_back(std::move(m));
  }
  return result;
}

std::vector<PairMatches> MatchOverlappingPairs(const std::vector<ViewFeatures>& features,
                                               const std::vector<Camera>& given_cameras,
                                               const MatchOptions& options, int num_threads) {
  return MatchViewPairs(features, given_cameras, SelectViewPairs(given_cameras, options), options, num_threads);
}

}  // namespace fvg
