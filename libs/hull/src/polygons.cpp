#include "fvg/hull/polygons.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>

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
    // One sub-pixel around the image, replicating the border: background touching the border
    // ends 1/8 px beyond it, and where the object touches the border the region simply goes on
    // outside the image. (A constant background ring made a zero-width background strip there:
    // the ring's contour and the object's outline overlapped along the padded row, two coplanar
    // cone faces of opposite orientation, and the per-face hull was not closed — Middlebury dino.)
    pad = 1;
    cv::copyMakeBorder(up, up, 1, 1, 1, 1, cv::BORDER_REPLICATE);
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
  // One contour -> polygon (empty when degenerate) with simplification tolerance `eps`.
  auto make_polygon = [&](std::size_t c, double eps) {
    std::vector<cv::Point2f> pts;
    pts.reserve(contours[c].size());
    // Sub-pixel X of the upsampled image is at original coordinate (X - pad + 0.5) / kUp - 0.5.
    for (const cv::Point& q : contours[c])
      pts.emplace_back((q.x - pad + 0.5f) / kUp - 0.5f, (q.y - pad + 0.5f) / kUp - 0.5f);
    std::vector<cv::Point2f> simplified;
    if (eps > 0.0 && pts.size() > 3)
      cv::approxPolyDP(pts, simplified, eps, /*closed=*/true);
    else
      simplified = pts;
    HullPolygon poly;
    if (simplified.size() < 3) return poly;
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
    if (poly.points.size() < 3) return HullPolygon{};
    const double area = SignedArea(poly.points);
    if (area == 0.0 || std::abs(area) < options.min_area_px) return HullPolygon{};
    // Outer boundaries counter-clockwise (positive area), holes clockwise: region on the left.
    if ((area > 0.0) == poly.is_hole) std::reverse(poly.points.begin(), poly.points.end());
    return poly;
  };
  std::vector<double> eps(contours.size(), options.simplify_px);
  std::vector<HullPolygon> polys(contours.size());
  for (std::size_t c = 0; c < contours.size(); ++c) polys[c] = make_polygon(c, eps[c]);
  // Simplification may make two polygon edges of one view cross or touch (two contours along a
  // thin strip, a contour along a narrow neck). The hull's cone faces then meet inside a view's
  // own region, which the per-face algorithm does not handle (open edges on DTU scan 24) and the
  // corefinement cone cannot be built. Such contours are simplified again with half the
  // tolerance, twice (not down to the raw lattice contour: thousands of edges, and lattice
  // contours can still touch).
  for (int round = 0; round < 3; ++round) {
    struct Edge {
      Eigen::Vector2d a, b;
      int contour, index;
    };
    std::vector<Edge> edges;
    for (std::size_t c = 0; c < polys.size(); ++c) {
      const auto& p = polys[c].points;
      for (std::size_t i = 0; i < p.size(); ++i)
        edges.push_back({p[i], p[(i + 1) % p.size()], static_cast<int>(c), static_cast<int>(i)});
    }
    auto orient = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
      const double v = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
      return v > 0.0 ? 1 : (v < 0.0 ? -1 : 0);
    };
    auto on_segment = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& q) {
      return std::min(a.x(), b.x()) <= q.x() && q.x() <= std::max(a.x(), b.x()) && std::min(a.y(), b.y()) <= q.y() &&
             q.y() <= std::max(a.y(), b.y());
    };
    // Sweep over x: edges sorted by their left end.
    std::vector<std::size_t> order(edges.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
      return std::min(edges[x].a.x(), edges[x].b.x()) < std::min(edges[y].a.x(), edges[y].b.x());
    });
    std::vector<char> bad(polys.size(), 0);
    bool any = false;
    for (std::size_t oi = 0; oi < order.size(); ++oi) {
      const Edge& e = edges[order[oi]];
      const double e_max = std::max(e.a.x(), e.b.x());
      for (std::size_t oj = oi + 1; oj < order.size(); ++oj) {
        const Edge& f = edges[order[oj]];
        if (std::min(f.a.x(), f.b.x()) > e_max) break;
        if (std::max(e.a.y(), e.b.y()) < std::min(f.a.y(), f.b.y()) || std::max(f.a.y(), f.b.y()) < std::min(e.a.y(), e.b.y()))
          continue;
        if (e.contour == f.contour) {
          const int n = static_cast<int>(polys[e.contour].points.size());
          if ((e.index + 1) % n == f.index || (f.index + 1) % n == e.index) continue;  // neighbours
        }
        const int o1 = orient(e.a, e.b, f.a), o2 = orient(e.a, e.b, f.b);
        const int o3 = orient(f.a, f.b, e.a), o4 = orient(f.a, f.b, e.b);
        const bool cross = o1 * o2 < 0 && o3 * o4 < 0;
        const bool touch = (o1 == 0 && on_segment(e.a, e.b, f.a)) || (o2 == 0 && on_segment(e.a, e.b, f.b)) ||
                           (o3 == 0 && on_segment(f.a, f.b, e.a)) || (o4 == 0 && on_segment(f.a, f.b, e.b));
        if (cross || touch) {
          bad[e.contour] = bad[f.contour] = 1;
          any = true;
        }
      }
    }
    if (!any) break;
    bool changed = false;
    for (std::size_t c = 0; c < polys.size(); ++c) {
      if (!bad[c] || round == 2) continue;
      eps[c] = 0.5 * eps[c];
      polys[c] = make_polygon(c, eps[c]);
      changed = true;
    }
    if (!changed) break;  // unsimplified contours that still touch: left as they are
  }
  for (HullPolygon& p : polys)
    if (!p.points.empty()) out.polygons.push_back(std::move(p));
  return out;
}

}  // namespace fvg
