#include "fvg/figures/scene_figure.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <opencv2/imgproc.hpp>

#include "canvas.h"
#include "draw_util.h"
#include "fvg/core/error.h"
#include "fvg/io/image_io.h"

namespace fvg {


namespace colors {
cv::Scalar Palette(std::size_t i) {
  static const cv::Scalar kColors[] = {kBlue, kOrange, kGreen, kRed, kPurple, kBrown, kPink,
                                       kGrey, kOlive, kCyan};
  return kColors[i % (sizeof(kColors) / sizeof(kColors[0]))];
}

cv::Scalar Ramp(double t) {
  // Piecewise-linear approximation of viridis (RGB stops), returned as BGR.
  static const double kStops[5][3] = {
      {68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  if (!std::isfinite(t)) t = 0;
  t = std::clamp(t, 0.0, 1.0) * 4.0;
  const int i = std::min(3, static_cast<int>(t));
  const double f = t - i;
  double rgb[3];
  for (int c = 0; c < 3; ++c) rgb[c] = kStops[i][c] * (1 - f) + kStops[i + 1][c] * f;
  return {rgb[2], rgb[1], rgb[0]};
}
}  // namespace colors

Camera OrbitCamera(const Eigen::Vector3d& target, double radius, double azimuth_deg,
                   double elevation_deg, int width, int height, double vertical_fov_deg) {
  Require(width > 0 && height > 0, "OrbitCamera: image size must be positive");
  Require(radius > 0 && std::isfinite(radius), "OrbitCamera: radius must be positive");
  Require(vertical_fov_deg > 1 && vertical_fov_deg < 170, "OrbitCamera: field of view out of range");
  CameraIntrinsics k;
  k.width = width;
  k.height = height;
  k.fy = 0.5 * height / std::tan(0.5 * vertical_fov_deg * M_PI / 180.0);
  k.fx = k.fy;
  k.cx = 0.5 * (width - 1);
  k.cy = 0.5 * (height - 1);
  const double half_extent_px = 0.4 * std::min(width, height);
  const double distance = radius / std::sin(std::atan(half_extent_px / k.fy));
  const double az = azimuth_deg * M_PI / 180.0, el = elevation_deg * M_PI / 180.0;
  const Eigen::Vector3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  const Eigen::Vector3d eye = target + distance * dir;
  // Near the zenith "up = +z" degenerates: use the horizontal direction away from the viewer.
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  if (std::abs(elevation_deg) > 85.0) up = -Eigen::Vector3d(std::cos(az), std::sin(az), 0.0);
  Camera camera;
  camera.intrinsics = k;
  camera.cam_from_world = LookAt(eye, target, up);
  return camera;
}

SceneFigure::SceneFigure(const Camera& view, const cv::Scalar& background)
    : view_(view), background_(background) {
  std::string why;
  Require(view_.intrinsics.width > 0 && view_.intrinsics.height > 0,
          "SceneFigure: the view camera has no image size");
}

std::optional<Eigen::Vector2d> SceneFigure::Project(const Eigen::Vector3d& point_world) const {
  const Eigen::Vector3d p = view_.cam_from_world * point_world;
  if (!(p.z() > near_)) return std::nullopt;
  return view_.intrinsics.Project(p);
}

void SceneFigure::AddLegend(const std::string& label, const cv::Scalar& color, bool line) {
  if (label.empty()) return;
  for (const auto& e : legend_)
    if (e.label == label) return;
  legend_.push_back({label, color, line});
}

void SceneFigure::AddPoints(const std::vector<Eigen::Vector3d>& points, const cv::Scalar& color,
                            int radius_px, const std::string& legend) {
  for (const auto& p : points) {
    const Eigen::Vector3d pc = view_.cam_from_world * p;
    if (!(pc.z() > near_) || !pc.allFinite()) continue;
    Primitive prim{Kind::kPoint, pc.z(), view_.intrinsics.Project(pc), {}, color, radius_px, {}};
    primitives_.push_back(std::move(prim));
  }
  AddLegend(legend, color, false);
}

void SceneFigure::AddColoredPoints(const std::vector<Eigen::Vector3d>& points,
                                   const std::vector<cv::Scalar>& point_colors, int radius_px,
                                   const std::string& legend, const cv::Scalar& legend_color) {
  Require(points.size() == point_colors.size(),
          "SceneFigure::AddColoredPoints: one colour per point is needed");
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d pc = view_.cam_from_world * points[i];
    if (!(pc.z() > near_) || !pc.allFinite()) continue;
    primitives_.push_back(
        {Kind::kPoint, pc.z(), view_.intrinsics.Project(pc), {}, point_colors[i], radius_px, {}});
  }
  AddLegend(legend, legend_color, false);
}

void SceneFigure::AddShadedPoints(const std::vector<Eigen::Vector3d>& points,
                                  const std::vector<Eigen::Vector3d>& normals,
                                  const cv::Scalar& color, int radius_px,
                                  const std::string& legend) {
  const bool have_normals = normals.size() == points.size();
  const Eigen::Vector3d eye = view_.Center();
  double zmin = std::numeric_limits<double>::infinity(), zmax = -zmin;
  if (!have_normals) {
    for (const auto& p : points) {
      const double z = view_.Depth(p);
      zmin = std::min(zmin, z);
      zmax = std::max(zmax, z);
    }
  }
  std::vector<cv::Scalar> shaded(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    double light;
    if (have_normals && normals[i].allFinite() && normals[i].norm() > 0.5) {
      const Eigen::Vector3d to_eye = (eye - points[i]).normalized();
      light = std::abs(normals[i].normalized().dot(to_eye));
    } else if (zmax > zmin) {
      light = 1.0 - (view_.Depth(points[i]) - zmin) / (zmax - zmin);
    } else {
      light = 1.0;
    }
    const double k = 0.35 + 0.65 * light;
    // Darken toward black and lift slightly toward white so the hue survives at both ends.
    shaded[i] = cv::Scalar(color[0] * k + 40 * (1 - k), color[1] * k + 40 * (1 - k),
                           color[2] * k + 40 * (1 - k));
  }
  AddColoredPoints(points, shaded, radius_px, legend, color);
}

void SceneFigure::PushSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                              const cv::Scalar& color, int thickness, bool dashed) {
  Eigen::Vector3d pa = view_.cam_from_world * a, pb = view_.cam_from_world * b;
  if (!pa.allFinite() || !pb.allFinite()) return;
  if (pa.z() <= near_ && pb.z() <= near_) return;
  // Clip at the near plane so lines that pass behind the camera do not wrap around.
  if (pa.z() <= near_ || pb.z() <= near_) {
    const double t = (near_ - pa.z()) / (pb.z() - pa.z());
    const Eigen::Vector3d cut = pa + t * (pb - pa);
    (pa.z() <= near_ ? pa : pb) = cut;
  }
  Primitive prim{Kind::kSegment, 0.5 * (pa.z() + pb.z()), view_.intrinsics.Project(pa),
                 view_.intrinsics.Project(pb), color, thickness, {}, dashed};
  primitives_.push_back(std::move(prim));
}

void SceneFigure::AddPolyline(const std::vector<Eigen::Vector3d>& points, const cv::Scalar& color,
                              int thickness_px, const std::string& legend, bool closed) {
  for (std::size_t i = 1; i < points.size(); ++i)
    PushSegment(points[i - 1], points[i], color, thickness_px);
  if (closed && points.size() > 2) PushSegment(points.back(), points.front(), color, thickness_px);
  AddLegend(legend, color, true);
}

void SceneFigure::AddSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                             const cv::Scalar& color, int thickness_px) {
  PushSegment(a, b, color, thickness_px);
}

void SceneFigure::AddMarker(const Eigen::Vector3d& point, const cv::Scalar& color, int radius_px,
                            const std::string& label, const std::string& legend) {
  const Eigen::Vector3d pc = view_.cam_from_world * point;
  if (pc.z() > near_ && pc.allFinite()) {
    const Eigen::Vector2d px = view_.intrinsics.Project(pc);
    // Markers are drawn slightly "nearer" than their depth so a surface point at the same place
    // does not cover them.
    primitives_.push_back({Kind::kMarker, pc.z() * 0.98, px, {}, color, radius_px, {}});
    if (!label.empty()) {
      primitives_.push_back({Kind::kText, -1, px + Eigen::Vector2d(radius_px + 3, -radius_px - 2),
                             {}, colors::kBlack, 1, label});
    }
  }
  AddLegend(legend, color, false);
}

void SceneFigure::AddArrow(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                           double length, const cv::Scalar& color, int thickness_px,
                           const std::string& legend) {
  if (direction.norm() < 1e-12) return;
  const Eigen::Vector3d tip = origin + direction.normalized() * length;
  PushSegment(origin, tip, color, thickness_px);
  // Arrow head: two short strokes in the plane of the shaft and the view direction.
  const Eigen::Vector3d to_eye = (view_.Center() - tip).normalized();
  Eigen::Vector3d side = direction.normalized().cross(to_eye);
  if (side.norm() < 1e-9) side = direction.unitOrthogonal();
  side.normalize();
  const Eigen::Vector3d back = tip - direction.normalized() * (0.25 * length);
  PushSegment(tip, back + side * (0.12 * length), color, thickness_px);
  PushSegment(tip, back - side * (0.12 * length), color, thickness_px);
  AddLegend(legend, color, true);
}

void SceneFigure::AddText(const Eigen::Vector3d& anchor, const std::string& text,
                          const cv::Scalar& color) {
  if (const auto px = Project(anchor)) {
    primitives_.push_back({Kind::kText, -1, *px, {}, color, 1, text});
  }
}

void SceneFigure::AddWorldAxes(const Eigen::Vector3d& origin, double length) {
  const Eigen::Vector3d axes[3] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                   Eigen::Vector3d::UnitZ()};
  const cv::Scalar axis_colors[3] = {colors::kRed, colors::kGreen, colors::kBlue};
  const char* names[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    AddArrow(origin, axes[i], length, axis_colors[i], 2);
    AddText(origin + axes[i] * (length * 1.12), names[i], axis_colors[i]);
  }
}

void SceneFigure::AddCameraFrustum(const Camera& camera, double depth, const cv::Scalar& color,
                                   const std::string& label, double axis_length,
                                   const std::string& legend) {
  const Eigen::Vector3d c = camera.Center();
  const Eigen::Vector3d axis = camera.OpticalAxis();
  const double w = camera.intrinsics.width, h = camera.intrinsics.height;
  const Eigen::Vector2d pixels[4] = {{-0.5, -0.5}, {w - 0.5, -0.5}, {w - 0.5, h - 0.5}, {-0.5, h - 0.5}};
  Eigen::Vector3d corners[4];
  for (int i = 0; i < 4; ++i) {
    const Ray ray = camera.ViewingRay(pixels[i]);
    corners[i] = c + ray.direction * (depth / std::max(1e-9, ray.direction.dot(axis)));
  }
  for (int i = 0; i < 4; ++i) {
    PushSegment(c, corners[i], color, 1);
    // The top edge (image row 0) thicker, so the camera's roll is visible.
    PushSegment(corners[i], corners[(i + 1) % 4], color, i == 0 ? 3 : 1);
  }
  if (axis_length > 0) PushSegment(c, c + axis * axis_length, color, 1, /*dashed=*/true);
  if (!label.empty()) AddText(c, label, color);
  if (const auto px = Project(c)) {
    primitives_.push_back({Kind::kMarker, view_.Depth(c), *px, {}, color, 3, {}});
  }
  AddLegend(legend, color, true);
}

void SceneFigure::AddGroundGrid(const Eigen::Vector3d& center, double half_size, int cells,
                                const cv::Scalar& color) {
  cells = std::max(1, cells);
  for (int i = 0; i <= cells; ++i) {
    const double s = -half_size + 2.0 * half_size * i / cells;
    PushSegment(center + Eigen::Vector3d(s, -half_size, 0), center + Eigen::Vector3d(s, half_size, 0),
                color, 1);
    PushSegment(center + Eigen::Vector3d(-half_size, s, 0), center + Eigen::Vector3d(half_size, s, 0),
                color, 1);
  }
}

void SceneFigure::AddShadedMesh(const TriangleMesh& mesh, const cv::Scalar& color, const std::string& legend) {
  const Eigen::Vector3d eye = view_.Center();
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d& a = mesh.vertices[f[0]];
    const Eigen::Vector3d& b = mesh.vertices[f[1]];
    const Eigen::Vector3d& c = mesh.vertices[f[2]];
    const Eigen::Vector3d pa = view_.cam_from_world * a, pb = view_.cam_from_world * b, pc = view_.cam_from_world * c;
    if (!(pa.z() > near_ && pb.z() > near_ && pc.z() > near_) || !pa.allFinite() || !pb.allFinite() || !pc.allFinite())
      continue;
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (!(n.norm() > 0)) continue;
    n.normalize();
    const Eigen::Vector3d centroid = (a + b + c) / 3.0;
    const double light = std::abs(n.dot((eye - centroid).normalized()));
    const double k = 0.3 + 0.7 * light;
    Primitive prim{Kind::kTriangle,
                   (pa.z() + pb.z() + pc.z()) / 3.0,
                   view_.intrinsics.Project(pa),
                   view_.intrinsics.Project(pb),
                   cv::Scalar(color[0] * k, color[1] * k, color[2] * k),
                   0,
                   {},
                   false,
                   view_.intrinsics.Project(pc)};
    primitives_.push_back(std::move(prim));
  }
  AddLegend(legend, color, false);
}

void SceneFigure::Draw(figures_detail::Canvas& canvas) const {
  namespace fd = figures_detail;
  canvas.Fill(background_);
  const cv::Size size = canvas.size();
  std::vector<std::size_t> order(primitives_.size());
  std::iota(order.begin(), order.end(), 0);
  // Far to near; text last (depth -1 is sorted out below).
  std::stable_sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) {
    return primitives_[i].depth > primitives_[j].depth;
  });
  auto pt = [](const Eigen::Vector2d& v) { return cv::Point2d(v.x(), v.y()); };
  for (const std::size_t index : order) {
    const Primitive& p = primitives_[index];
    switch (p.kind) {
      case Kind::kPoint:
        if (p.size <= 0) {
          canvas.Dot(pt(p.a), p.color);
        } else {
          canvas.Disc(pt(p.a), p.size, p.color);
        }
        break;
      case Kind::kSegment:
        canvas.Line(pt(p.a), pt(p.b), p.color, p.size, p.dashed);
        break;
      case Kind::kMarker:
        canvas.Disc(pt(p.a), p.size, p.color);
        canvas.Ring(pt(p.a), p.size, colors::kBlack, 1);
        break;
      case Kind::kTriangle:
        canvas.FillPolygon({pt(p.a), pt(p.b), pt(p.c)}, p.color);
        break;
      case Kind::kText:
        break;
    }
  }
  for (const Primitive& p : primitives_) {
    if (p.kind != Kind::kText) continue;
    canvas.Text(p.text, {std::round(p.a.x()), std::round(p.a.y())}, 0.45, p.color, fd::Anchor::kStart, true);
  }
  const double title_scale = std::clamp(size.width / 1100.0, 0.45, 0.8);
  if (!title_.empty()) {
    const cv::Size text = fd::TextSize(title_, title_scale, 1);
    canvas.Text(title_, {size.width / 2.0, text.height + 10.0}, title_scale, colors::kBlack, fd::Anchor::kMiddle, true);
  }
  if (show_legend_ && !legend_.empty()) {
    std::vector<fd::LegendItem> items;
    for (const auto& e : legend_) items.push_back({e.label, e.color, e.line});
    const cv::Size box = fd::LegendSize(items);
    fd::DrawLegend(canvas, items, {size.width - 8.0 - box.width, title_.empty() ? 8.0 : 34.0});
  }
  if (!footnote_.empty()) canvas.Text(footnote_, {8.0, size.height - 8.0}, 0.4, cv::Scalar(60, 60, 60), fd::Anchor::kStart, true);
}

cv::Mat TileImages(const std::vector<cv::Mat>& images, const std::vector<std::string>& captions,
                   int columns, const std::string& title) {
  Require(!images.empty(), "TileImages: no images");
  Require(columns > 0, "TileImages: columns must be positive");
  const cv::Size cell = images.front().size();
  const int caption_h = 26, title_h = title.empty() ? 0 : 34, pad = 6;
  const int n = static_cast<int>(images.size());
  const int cols = std::min(columns, n);
  const int rows = (n + cols - 1) / cols;
  cv::Mat canvas((cell.height + caption_h + pad) * rows + title_h + pad,
                 (cell.width + pad) * cols + pad, CV_8UC3, cv::Scalar::all(255));
  auto centred = [&](const std::string& text, int x, int y, double scale) {
    const cv::Size size = figures_detail::TextSize(text, scale, 1);
    cv::putText(canvas, text, {x - size.width / 2, y}, figures_detail::kFont, scale, colors::kBlack, 1, cv::LINE_AA);
  };
  if (!title.empty()) centred(title, canvas.cols / 2, 24, 0.65);
  for (int i = 0; i < n; ++i) {
    cv::Mat tile = images[i];
    if (tile.channels() == 1) cv::cvtColor(tile, tile, cv::COLOR_GRAY2BGR);
    if (tile.size() != cell) cv::resize(tile, tile, cell, 0, 0, cv::INTER_AREA);
    const int r = i / cols, c = i % cols;
    const int x = pad + c * (cell.width + pad);
    const int y = title_h + pad + r * (cell.height + caption_h + pad);
    tile.copyTo(canvas(cv::Rect(x, y, cell.width, cell.height)));
    cv::rectangle(canvas, cv::Rect(x - 1, y - 1, cell.width + 2, cell.height + 2),
                  cv::Scalar(180, 180, 180), 1);
    if (i < static_cast<int>(captions.size())) {
      centred(captions[i], x + cell.width / 2, y + cell.height + 18, 0.5);
    }
  }
  return canvas;
}

}  // namespace fvg
