#include "fvg/sim/noise.h"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "fvg/core/error.h"

namespace fvg {
namespace {

// world_from_cam of a cam_from_world, as (rotation, centre).
struct CameraPose {
  Eigen::Quaterniond world_from_cam;
  Eigen::Vector3d center;
};
CameraPose ToCameraPose(const Rigid3d& cam_from_world) {
  const Rigid3d world_from_cam = cam_from_world.Inverse();
  return {world_from_cam.rotation, world_from_cam.translation};
}
Rigid3d FromCameraPose(const CameraPose& pose) {
  return Rigid3d(pose.world_from_cam.normalized(), pose.center).Inverse();
}
}  // namespace

bool PoseErrorOptions::Check(std::string* why) const {
  for (double v : {rotation_deg, translation_m, hand_eye_rotation_deg, hand_eye_translation_m}) {
    if (!(std::isfinite(v) && v >= 0)) {
      if (why) *why = "pose error magnitudes must be finite and >= 0";
      return false;
    }
  }
  if (rotation_deg > 180 || hand_eye_rotation_deg > 180) {
    if (why) *why = "pose rotation errors must be <= 180 degrees";
    return false;
  }
  return true;
}

Eigen::Vector3d RandomUnitVector(std::mt19937_64* rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  for (;;) {
    const Eigen::Vector3d v(normal(*rng), normal(*rng), normal(*rng));
    const double n = v.norm();
    if (n > 1e-9) return v / n;
  }
}

Rigid3d DrawHandEyeOffset(const PoseErrorOptions& options, std::mt19937_64* rng) {
  if (options.hand_eye_rotation_deg == 0 && options.hand_eye_translation_m == 0) return Rigid3d();
  const Eigen::Vector3d axis = RandomUnitVector(rng);
  const Eigen::Vector3d direction = RandomUnitVector(rng);
  return Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(options.hand_eye_rotation_deg * std::numbers::pi / 180.0, axis)),
                 options.hand_eye_translation_m * direction);
}

Rigid3d PerturbPose(const Rigid3d& cam_from_world_true, const PoseErrorOptions& options,
                    const Rigid3d& hand_eye, std::mt19937_64* rng) {
  // Hand-eye: world_from_cam_given = world_from_cam_true * E (camera-frame offset).
  Rigid3d cam_from_world = (cam_from_world_true.Inverse() * hand_eye).Inverse();
  if (options.rotation_deg == 0 && options.translation_m == 0) return cam_from_world;
  // Draw both vectors always so the random sequence does not depend on which error is zero.
  const Eigen::Vector3d axis = RandomUnitVector(rng);
  const Eigen::Vector3d direction = RandomUnitVector(rng);
  CameraPose pose = ToCameraPose(cam_from_world);
  pose.world_from_cam =
      pose.world_from_cam * Eigen::Quaterniond(Eigen::AngleAxisd(options.rotation_deg * std::numbers::pi / 180.0, axis));
  pose.center += options.translation_m * direction;
  return FromCameraPose(pose);
}

bool SilhouetteErrorOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (std::abs(grow_px) > 100) return fail("silhouette grow must be within +-100 pixels");
  if (!(boundary_flip_probability >= 0 && boundary_flip_probability <= 1))
    return fail("boundary flip probability must be in [0, 1]");
  if (spurious_blobs < 0) return fail("spurious blob count must be >= 0");
  if (!(spurious_blob_radius_px > 0)) return fail("spurious blob radius must be positive");
  return true;
}

cv::Mat ApplySilhouetteErrors(const cv::Mat& mask, const SilhouetteErrorOptions& options,
                              std::uint64_t seed) {
  Require(mask.type() == CV_8UC1, "ApplySilhouetteErrors: mask must be CV_8UC1");
  cv::Mat out = mask.clone();
  if (options.grow_px != 0) {
    const int r = std::abs(options.grow_px);
    const cv::Mat disc = cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * r + 1, 2 * r + 1});
    if (options.grow_px > 0) cv::dilate(out, out, disc);
    else cv::erode(out, out, disc);
  }
  std::mt19937_64 rng(seed);
  if (options.boundary_flip_probability > 0) {
    cv::Mat grown, shrunk;
    const cv::Mat cross = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
    cv::dilate(out, grown, cross);
    cv::erode(out, shrunk, cross);
    std::bernoulli_distribution flip(options.boundary_flip_probability);
    for (int v = 0; v < out.rows; ++v) {
      auto* row = out.ptr<unsigned char>(v);
      const auto* g = grown.ptr<unsigned char>(v);
      const auto* s = shrunk.ptr<unsigned char>(v);
      for (int u = 0; u < out.cols; ++u) {
        if (g[u] != s[u] && flip(rng)) row[u] = row[u] ? 0 : 255;
      }
    }
  }
  if (options.spurious_blobs > 0) {
    std::uniform_real_distribution<double> ux(0, out.cols - 1), uy(0, out.rows - 1);
    int placed = 0;
    for (int attempt = 0; attempt < options.spurious_blobs * 50 && placed < options.spurious_blobs;
         ++attempt) {
      const cv::Point c(static_cast<int>(ux(rng)), static_cast<int>(uy(rng)));
      if (mask.at<unsigned char>(c) != 0) continue;  // false positives on the background only
      cv::circle(out, c, static_cast<int>(std::lround(options.spurious_blob_radius_px)),
                 cv::Scalar(255), cv::FILLED);
      ++placed;
    }
  }
  return out;
}

}  // namespace fvg
