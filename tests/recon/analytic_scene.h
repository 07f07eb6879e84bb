#pragma once
// Analytic test scenes for reconstruction: the paper's camera stations around an object and
// masks rasterised exactly from analytic shapes (a pixel is object when the ray through its
// centre meets the shape), independent of any renderer and of the code under test.
#include <Eigen/Dense>
#include <cmath>
#include <functional>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "fvg/core/camera.h"

namespace fvg::testing {

// A ray hit test: does the ray origin + s * direction (s > 0) meet the shape?
using RayHit = std::function<bool(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction)>;

// Paper stations (stage 1): top view, n1 views at alpha1 from the vertical, n2 at alpha2,
// all at `distance` from `target`, looking at it.
inline std::vector<Camera> PaperStations(const Eigen::Vector3d& target, double distance, int width, int height,
                                         double focal, int n1 = 4, int n2 = 8, double alpha1_deg = 45,
                                         double alpha2_deg = 80) {
  CameraIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = k.fy = focal;
  k.cx = (width - 1) * 0.5;
  k.cy = (height - 1) * 0.5;
  std::vector<Camera> cams;
  cams.push_back({k, LookAt(target + Eigen::Vector3d(0, 0, distance), target, Eigen::Vector3d::UnitY())});
  const double pi = 3.14159265358979323846;
  for (int ring = 0; ring < 2; ++ring) {
    const int n = ring == 0 ? n1 : n2;
    const double a = (ring == 0 ? alpha1_deg : alpha2_deg) * pi / 180.0;
    for (int i = 0; i < n; ++i) {
      const double phi = 2 * pi * i / n + ring * 0.3;
      const Eigen::Vector3d eye =
          target + distance * Eigen::Vector3d(std::sin(a) * std::cos(phi), std::sin(a) * std::sin(phi), std::cos(a));
      cams.push_back({k, LookAt(eye, target, Eigen::Vector3d::UnitZ())});
    }
  }
  return cams;
}

inline Eigen::Vector3d PixelRayDirection(const Camera& cam, double x, double y) {
  const Eigen::Vector3d in_cam((x - cam.intrinsics.cx) / cam.intrinsics.fx, (y - cam.intrinsics.cy) / cam.intrinsics.fy,
                               1.0);
  return (cam.cam_from_world.rotation.conjugate() * in_cam).normalized();
}

inline cv::Mat RasteriseMask(const Camera& cam, const RayHit& hit) {
  cv::Mat mask(cam.intrinsics.height, cam.intrinsics.width, CV_8UC1, cv::Scalar(0));
  const Eigen::Vector3d origin = cam.Center();
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x)
      if (hit(origin, PixelRayDirection(cam, x, y))) mask.at<std::uint8_t>(y, x) = 255;
  return mask;
}

// Anti-aliased mask: grey level = fraction of `samples` x `samples` sub-pixel rays that hit
// (computed only where the 3x3 neighbourhood of pixel-centre hits is mixed).
inline cv::Mat RasteriseCoverage(const Camera& cam, const RayHit& hit, int samples = 6) {
  const cv::Mat centre = RasteriseMask(cam, hit);
  cv::Mat lo, hi;
  cv::erode(centre, lo, cv::Mat());
  cv::dilate(centre, hi, cv::Mat());
  cv::Mat out = centre.clone();
  const Eigen::Vector3d origin = cam.Center();
  for (int y = 0; y < out.rows; ++y)
    for (int x = 0; x < out.cols; ++x) {
      if (lo.at<std::uint8_t>(y, x) == hi.at<std::uint8_t>(y, x)) continue;
      int count = 0;
      for (int j = 0; j < samples; ++j)
        for (int i = 0; i < samples; ++i)
          count += hit(origin, PixelRayDirection(cam, x - 0.5 + (i + 0.5) / samples, y - 0.5 + (j + 0.5) / samples));
      out.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(std::lround(255.0 * count / (samples * samples)));
    }
  return out;
}

// Ellipsoid {S + A y : |y| <= 1}, A = rotation * diag(semi_axes).
struct Ellipsoid {
  Eigen::Vector3d center;
  Eigen::Matrix3d A;
  Eigen::Matrix3d Ainv;
  Ellipsoid(const Eigen::Vector3d& c, const Eigen::Matrix3d& a) : center(c), A(a), Ainv(a.inverse()) {}
  bool Hit(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    const Eigen::Vector3d y0 = Ainv * (o - center);
    const Eigen::Vector3d w = Ainv * d;
    const double b = y0.dot(w);
    const double disc = b * b - w.squaredNorm() * (y0.squaredNorm() - 1.0);
    return disc >= 0.0 && b < 0.0;
  }
  bool Contains(const Eigen::Vector3d& p) const { return (Ainv * (p - center)).squaredNorm() <= 1.0; }
  RayHit AsHit() const {
    return [e = *this](const Eigen::Vector3d& o, const Eigen::Vector3d& d) { return e.Hit(o, d); };
  }
};

inline Ellipsoid MakeSphere(const Eigen::Vector3d& c, double r) { return Ellipsoid(c, r * Eigen::Matrix3d::Identity()); }

// Torus around the z axis through `center`: core radius R, tube radius r. Ray hit by the minimum
// distance from the ray to the core circle (dense sampling of the circle angle + refinement).
struct Torus {
  Eigen::Vector3d center;
  double R, r;
  double DistanceToCore(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d q = p - center;
    const double rho = std::hypot(q.x(), q.y());
    return std::hypot(rho - R, q.z());
  }
  bool Hit(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    // Ray marching with the exact distance bound (sphere tracing): distance to the torus is
    // DistanceToCore - r, 1-Lipschitz.
    double s = 0.0;
    for (int i = 0; i < 400; ++i) {
      const double dist = DistanceToCore(o + s * d) - r;
      if (dist < 1e-7) return true;
      s += dist;
      if (s > 10.0) return false;
    }
    return false;
  }
  RayHit AsHit() const {
    return [t = *this](const Eigen::Vector3d& o, const Eigen::Vector3d& dd) { return t.Hit(o, dd); };
  }
};

// Signed angular distance (radians; > 0 outside) from the ray `d` to the boundary of the
// viewing cone of a shape seen from `apex`: the smallest rotation of d (searched over 64
// directions, then refined by bisection) that flips the hit status. An upper bound of the true
// value within the angular search resolution.
inline double SignedConeAngle(const RayHit& hit, const Eigen::Vector3d& apex, const Eigen::Vector3d& d,
                              double max_angle = 0.2) {
  const bool inside = hit(apex, d);
  Eigen::Vector3d e1 = d.unitOrthogonal();
  Eigen::Vector3d e2 = d.cross(e1);
  double best = max_angle;
  const double pi = 3.14159265358979323846;
  for (int k = 0; k < 64; ++k) {
    const double psi = 2 * pi * k / 64;
    const Eigen::Vector3d axis = std::cos(psi) * e1 + std::sin(psi) * e2;
    auto rotated = [&](double a) { return (std::cos(a) * d + std::sin(a) * axis).normalized(); };
    double lo = 0.0, hi = -1.0;
    for (double a = best / 64; a <= best; a *= 2.0) {
      if (hit(apex, rotated(a)) != inside) {
        hi = a;
        break;
      }
      lo = a;
    }
    if (hi < 0) continue;
    for (int it = 0; it < 40; ++it) {
      const double mid = 0.5 * (lo + hi);
      (hit(apex, rotated(mid)) != inside ? hi : lo) = mid;
    }
    best = std::min(best, hi);
  }
  return inside ? -best : best;
}

// Pixels per radian near the optical axis.
inline double FocalPx(const Camera& cam) { return std::max(cam.intrinsics.fx, cam.intrinsics.fy); }

}  // namespace fvg::testing
