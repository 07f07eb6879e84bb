#pragma once
// Analytic silhouettes for hull tests: masks of a sphere and of an axis-aligned box rendered by
// exact ray tests per pixel centre (independent of the code under test).
#include <Eigen/Core>
#include <cmath>
#include <opencv2/core.hpp>
#include <vector>

#include "fvg/core/camera.h"

namespace fvg::testing {

inline Camera MakeCamera(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, int w, int h, double f,
                         const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ()) {
  Camera c;
  c.intrinsics.width = w;
  c.intrinsics.height = h;
  c.intrinsics.fx = c.intrinsics.fy = f;
  c.intrinsics.cx = 0.5 * (w - 1);
  c.intrinsics.cy = 0.5 * (h - 1);
  c.cam_from_world = LookAt(eye, target, up);
  return c;
}

// Paper-like stations around `target`: one from the top, then n1 at 45 deg and n2 at 80 deg
// from the vertical, at distance `dist`.
inline std::vector<Camera> Stations(const Eigen::Vector3d& target, double dist, int n1, int n2, int w, int h,
                                    double f) {
  std::vector<Camera> cams;
  cams.push_back(MakeCamera(target + Eigen::Vector3d(0, 0, dist), target, w, h, f, Eigen::Vector3d::UnitY()));
  auto ring = [&](int n, double alpha_deg, double phase) {
    const double a = alpha_deg * M_PI / 180.0;
    for (int k = 0; k < n; ++k) {
      const double t = 2.0 * M_PI * k / n + phase;
      const Eigen::Vector3d eye = target + dist * Eigen::Vector3d(std::sin(a) * std::cos(t), std::sin(a) * std::sin(t), std::cos(a));
      cams.push_back(MakeCamera(eye, target, w, h, f));
    }
  };
  ring(n1, 45.0, 0.1);
  ring(n2, 80.0, 0.3);
  return cams;
}

inline cv::Mat SphereMask(const Camera& cam, const Eigen::Vector3d& center, double radius) {
  cv::Mat m(cam.intrinsics.height, cam.intrinsics.width, CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) {
      const Ray r = cam.ViewingRay(Eigen::Vector2d(x, y));
      const Eigen::Vector3d oc = center - r.origin;
      const double t = oc.dot(r.direction);
      if (t > 0 && (oc - t * r.direction).norm() < radius) m.at<std::uint8_t>(y, x) = 255;
    }
  return m;
}

inline cv::Mat BoxMask(const Camera& cam, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  cv::Mat m(cam.intrinsics.height, cam.intrinsics.width, CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) {
      const Ray r = cam.ViewingRay(Eigen::Vector2d(x, y));
      double t0 = 0.0, t1 = 1e30;
      for (int a = 0; a < 3; ++a) {
        const double inv = 1.0 / r.direction[a];
        double ta = (lo[a] - r.origin[a]) * inv, tb = (hi[a] - r.origin[a]) * inv;
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
      }
      if (t0 < t1) m.at<std::uint8_t>(y, x) = 255;
    }
  return m;
}

}  // namespace fvg::testing
