#pragma once
// Test support: a blob-textured plane z = 0 rendered exactly by homographies (the true
// correspondence of every pixel between two views is known in closed form).
#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "fvg/core/camera.h"

namespace fvg::testing {

constexpr double kPlaneHalf = 0.3;  // the texture covers [-0.3, 0.3]^2 m of the plane z = 0
constexpr int kTextureSize = 1024;

// Smooth random texture (uniform noise blurred by a Gaussian of `sigma_px`), 8-bit.
inline cv::Mat BlobTexture(std::uint64_t seed, double sigma_px) {
  cv::Mat noise(kTextureSize, kTextureSize, CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0.0, 1.0);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), sigma_px);
  cv::Mat out;
  cv::normalize(noise, out, 0, 255, cv::NORM_MINMAX, CV_8U);
  return out;
}

// Image-from-texture homography of the plane z = 0: H = K [r1 r2 t] composed with the map from
// texture pixels to plane coordinates.
inline Eigen::Matrix3d ImageFromTexture(const Camera& camera) {
  const double s = 2 * kPlaneHalf / (kTextureSize - 1);
  Eigen::Matrix3d world_from_texture;
  world_from_texture << s, 0, -kPlaneHalf, 0, s, -kPlaneHalf, 0, 0, 1;
  const Eigen::Matrix3d R = camera.cam_from_world.RotationMatrix();
  Eigen::Matrix3d plane;
  plane.col(0) = R.col(0);
  plane.col(1) = R.col(1);
  plane.col(2) = camera.cam_from_world.translation;
  return camera.intrinsics.K() * plane * world_from_texture;
}

// The textured plane as `camera` sees it (black outside the texture).
inline cv::Mat RenderTexturedPlane(const cv::Mat& texture, const Camera& camera) {
  const Eigen::Matrix3d H = ImageFromTexture(camera);
  cv::Mat Hcv(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Hcv.at<double>(r, c) = H(r, c);
  cv::Mat image;
  cv::warpPerspective(texture, image, Hcv, cv::Size(camera.intrinsics.width, camera.intrinsics.height),
                      cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
  return image;
}

}  // namespace fvg::testing
