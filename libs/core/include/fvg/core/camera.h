#pragma once
// Pinhole camera with the OpenCV distortion model. Conventions (docs/architecture.md):
// pixel (0,0) is the centre of the top-left pixel, x right, y down, the camera looks along +z.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "fvg/core/rigid3.h"

namespace fvg {

// Bounds of a valid camera (CameraIntrinsics::IsValid): image sides, focal lengths relative to the
// larger image side (field of view ~179 down to ~0.006 degrees), distortion coefficients.
inline constexpr int kMaxImageSide = 1 << 20;
inline constexpr double kMinFocalPerSide = 1e-2;
inline constexpr double kMaxFocalPerSide = 1e4;
inline constexpr double kMaxDistortionCoefficient = 1e4;

// Intrinsics. `distortion` holds OpenCV's (k1, k2, p1, p2[, k3[, k4, k5, k6]]): 0, 4, 5 or 8 values.
struct CameraIntrinsics {
  int width = 0;
  int height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::vector<double> distortion;

  Eigen::Matrix3d K() const;
  bool HasDistortion() const;
  bool IsValid(std::string* why = nullptr) const;

  // Camera-frame point (z > 0 expected) to pixel, with distortion.
  Eigen::Vector2d Project(const Eigen::Vector3d& point_cam) const;
  // Normalised image plane (x/z, y/z) to pixel, with distortion.
  Eigen::Vector2d ImageFromNormalized(const Eigen::Vector2d& normalized) const;
  // Pixel to the normalised image plane (undistorted; iterative inverse of the distortion).
  Eigen::Vector2d NormalizedFromImage(const Eigen::Vector2d& pixel) const;
  // True when the pixel centre lies inside the image [-0.5, w-0.5) x [-0.5, h-0.5).
  bool InImage(const Eigen::Vector2d& pixel) const;
  // Intrinsics of the same camera with the image scaled by `factor` (e.g. 0.5 for half size).
  CameraIntrinsics Scaled(double factor) const;
};

struct Ray {
  Eigen::Vector3d origin;
  Eigen::Vector3d direction;  // unit
};

// A camera in the world: intrinsics plus the pose cam_from_world.
struct Camera {
  CameraIntrinsics intrinsics;
  Rigid3d cam_from_world;

  Eigen::Vector3d Center() const;           // camera centre in world coordinates
  Eigen::Vector3d OpticalAxis() const;      // unit +z of the camera, in world coordinates
  // Projects a world point; std::nullopt when it is behind (or on) the camera plane.
  std::optional<Eigen::Vector2d> ProjectWorld(const Eigen::Vector3d& point_world) const;
  // Depth of a world point along the optical axis (negative: behind the camera).
  double Depth(const Eigen::Vector3d& point_world) const;
  // Viewing ray through a pixel, in world coordinates.
  Ray ViewingRay(const Eigen::Vector2d& pixel) const;
  // P = K [R | t] (ignores distortion).
  Eigen::Matrix<double, 3, 4> ProjectionMatrix() const;
  bool IsValid(std::string* why = nullptr) const;
};

// Rotation taking camera axes so that +z looks from `eye` toward `target`, with image "up"
// (-y) as close to `up_world` as possible. Returns cam_from_world.
Rigid3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
               const Eigen::Vector3d& up_world = Eigen::Vector3d::UnitZ());

// Decomposes P = K [R | t] (RQ decomposition, positive diagonal of K, det R = +1).
// Throws fvg::Error when P is degenerate.
void DecomposeProjectionMatrix(const Eigen::Matrix<double, 3, 4>& P, Eigen::Matrix3d* K,
                               Rigid3d* cam_from_world);

}  // namespace fvg
