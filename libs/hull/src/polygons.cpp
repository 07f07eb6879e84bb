#include "fvg/hull/polygons.h"

#include <opencv2/imgproc.hpp>

#include "fvg/core/error.h"

namespace fvg {

double SignedArea(const std::vector<Eigen::Vector2d>& polygon) {
  double twice = 0.0;
  for (std::size_t k = 0, n = polygon.size(); k < n; ++k) {
    const Eigen::Vector2d& a = polygon[k];
    const Eigen::Vector2d& b = polygon[(k + 1) % n];
    twice += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * twice;
}

std::size_t ViewPolygons::NumEdges() const {
  std::size_t n = 0;
  for (const HullPolygon& p : polygons) n += p.points.size();
  return n;
}

bool ViewPolygons::Contains(const Eigen::Vector3d& point_world) const {
  const Eigen::Vector3d p = camera.cam_from_world * point_world;
  if (!(p.z() > 0.0)) return false;
  const CameraIntrinsics& k = camera.intrinsics;
  const double x = k.fx * p.x() / p.z() + k.cx;
  const double y = k.fy * p.y() / p.z() + k.cy;
  bool odd = false;
  for (const HullPolygon& poly : polygons) {
    const std::size_t n = poly.points.size();
    for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
      const Eigen::Vector2d& a = poly.points[i];
      const Eigen::Vector2d& b = poly.points[j];
      if ((a.y() > y) != (b.y() > y) && x < (b.x() - a.x()) * (y - a.y()) / (b.y() - a.y()) + a.x())
        odd = !odd;
    }
  }
  return odd != inverted;
}

bool SilhouettePolygonOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(simplify_px >= 0.0 && simplify_px <= 5.0)) return fail("simplify_px must be in [0, 5]");
  if (!(min_area_px >= 0.0)) return fail("min_area_px must be >= 0");
  return true;
}

ViewPolygons PolygonsFromMask(const Camera& camera, const cv::Mat& mask,
                              const SilhouettePolygonOptions& options) {
  std::string why;
  Require(options.Check(&why), "silhouette polygon options: ", why);
  Require(!mask.empty() && mask.type() == CV_8UC1, "PolygonsFromMask: mask must be CV_8UC1");
  Require(mask.cols == camera.intrinsics.width && mask.rows == camera.intrinsics.height,
          "PolygonsFromMask: mask size " + std::to_string(mask.cols) + "x" + std::to_string(mask.rows) +
              " differs from the camera's " + std::to_string(camera.intrinsics.width) + "x" +
              std::to_string(camera.intrinsics.height));
  const bool inverted = options.outside_image != OutsideImagePolicy::kOutside;

  cv::Mat binary = mask != 0;  // 0 / 255
  const bool touches_border = cv::countNonZero(binary.row(0)) > 0 || cv::countNonZero(binary.row(binary.rows - 1)) > 0 ||
                              cv::countNonZero(binary.col(0)) > 0 || cv::countNonZero(binary.col(binary.cols - 1)) > 0;
  if (inverted) binary = 255 - binary;  // the background
  // Bilinear iso-0.5 outline (the sub-pixel boundary of VisualHullTest), sampled on a 4x grid:
  // upsample with INTER_LINEAR (pixel-centre aligned) and threshold at half level.
  constexpr int kUp = 4;
  cv::Mat up;
  cv::resize(binary, up, cv::Size(), kUp, kUp, cv::INTER_LINEAR);
  up = up >= 128;
  int pad = 0;
  if (inverted) {
    // One background sub-pixel around the image: background touching the border ends beyond it.
    pad = 1;
    cv::copyMakeBorder(up, up, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(255));
  }
  std::vector<std::vector<cv::Point>> contours;
  std::vector<cv::Vec4i> hierarchy;
  cv::findContours(up, contours, hierarchy, cv::RETR_CCOMP, cv::CHAIN_APPROX_NONE);

  ViewPolygons out;
  out.camera = camera;
  out.inverted = inverted;
  out.touches_border = touches_border;
  const CameraIntrinsics& k = camera.intrinsics;
  const bool distorted = k.HasDistortion();
  for (std::size_t c = 0; c < contours.size(); ++c) {
    std::vector<cv::Point2f> pts;
    pts.reserve(contours[c].size());
    // Sub-pixel X of the upsampled image is at original coordinate (X - pad + 0.5) / kUp - 0.5.
    for (const cv::Point& q : contours[c])
      pts.emplace_back((q.x - pad + 0.5f) / kUp - 0.5f, (q.y - pad + 0.5f) / kUp - 0.5f);
    std::vector<cv::Point2f> simplified;
    if (options.simplify_px > 0.0 && pts.size() > 3)
      cv::approxPolyDP(pts, simplified, options.simplify_px, /*closed=*/true);
    else
      simplified = pts;
    if (simplified.size() < 3) continue;
    HullPolygon poly;
    poly.is_hole = hierarchy[c][3] >= 0;
    for (const cv::Point2f& q : simplified) {
      Eigen::Vector2d px(q.x, q.y);
      if (distorted) {
        const Eigen::Vector2d n = k.NormalizedFromImage(px);
        px = Eigen::Vector2d(k.fx * n.x() + k.cx, k.fy * n.y() + k.cy);
      }
      if (!poly.points.empty() && (poly.points.back() - px).squaredNorm() == 0.0) continue;
      poly.points.push_back(px);
    }
    while (poly.points.size() > 1 && (poly.points.front() - poly.points.back()).squaredNorm() == 0.0)
      poly.points.pop_back();
    if (poly.points.size() < 3) continue;
    const double area = SignedArea(poly.points);
    if (area == 0.0 || std::abs(area) < options.min_area_px) continue;
    // Outer boundaries counter-clockwise (positive area), holes clockwise: region on the left.
    if ((area > 0.0) == poly.is_hole) std::reverse(poly.points.begin(), poly.points.end());
    out.polygons.push_back(std::move(poly));
  }
  return out;
}

}  // namespace fvg
