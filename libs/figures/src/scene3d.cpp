#include "fvg/figures/scene3d.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <unordered_map>
#include <unordered_set>

#include "draw_util.h"
#include "fvg/core/error.h"
#include "fvg/figures/scene_figure.h"

namespace fvg {

namespace fd = figures_detail;

namespace {

std::string Hex(const cv::Scalar& bgr) {
  char buffer[8];
  auto c = [](double v) { return static_cast<int>(std::clamp(std::lround(v), 0L, 255L)); };
  std::snprintf(buffer, sizeof(buffer), "#%02x%02x%02x", c(bgr[2]), c(bgr[1]), c(bgr[0]));
  return buffer;
}

template <class T>
std::string Encode(const std::vector<T>& values) {
  // Little-endian on every platform this builds for (x86-64, arm64); the viewer reads typed
  // arrays in the platform's order, which is little-endian there too.
  return fd::Base64(values.data(), values.size() * sizeof(T));
}

// Positions quantised to 16 bits per coordinate over their bounding box:
// {"q": [min_x, min_y, min_z, step_x, step_y, step_z], "p": base64 uint16 x 3n}.
void EncodePositions(const std::vector<Eigen::Vector3d>& points, Json* layer) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if (points.empty()) lo = hi = Eigen::Vector3d::Zero();
  Eigen::Vector3d step = (hi - lo) / 65535.0;
  for (int k = 0; k < 3; ++k)
    if (!(step[k] > 0)) step[k] = 1e-9;
  std::vector<std::uint16_t> q;
  q.reserve(points.size() * 3);
  for (const auto& p : points)
    for (int k = 0; k < 3; ++k)
      q.push_back(static_cast<std::uint16_t>(std::clamp(std::lround((p[k] - lo[k]) / step[k]), 0L, 65535L)));
  (*layer)["q"] = {lo.x(), lo.y(), lo.z(), step.x(), step.y(), step.z()};
  (*layer)["p"] = Encode(q);
  (*layer)["n"] = points.size();
}

void EncodeIndices(const std::vector<std::uint32_t>& indices, std::size_t vertex_count, Json* layer) {
  if (vertex_count <= 65536) {
    std::vector<std::uint16_t> small(indices.begin(), indices.end());
    (*layer)["i"] = Encode(small);
    (*layer)["i32"] = false;
  } else {
    (*layer)["i"] = Encode(indices);
    (*layer)["i32"] = true;
  }
}

void EncodeColors(const std::vector<cv::Scalar>& colors, Json* layer) {
  std::vector<std::uint8_t> rgb;
  rgb.reserve(colors.size() * 3);
  for (const auto& c : colors)
    for (const int k : {2, 1, 0}) rgb.push_back(static_cast<std::uint8_t>(std::clamp(std::lround(c[k]), 0L, 255L)));
  (*layer)["c"] = Encode(rgb);
}

Json BaseLayer(const std::string& name, const std::string& kind, const LayerStyle& style) {
  return {{"name", name},
          {"kind", kind},
          {"color", Hex(style.color)},
          {"opacity", std::clamp(style.opacity, 0.0, 1.0)},
          {"visible", style.visible},
          {"flat", style.flat}};
}

Json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

TriangleMesh DecimateForDisplay(const TriangleMesh& mesh, std::size_t max_faces, const std::vector<cv::Scalar>* colors,
                                std::vector<cv::Scalar>* out_colors) {
  const bool with_colors = colors != nullptr && colors->size() == mesh.vertices.size() && out_colors != nullptr;
  if (mesh.faces.size() <= max_faces || mesh.vertices.empty() || max_faces < 4) {
    if (with_colors) *out_colors = *colors;
    return mesh;
  }
  const Eigen::Vector3d lo = mesh.BoundingMin();
  const double area = std::max(mesh.SurfaceArea(), 1e-30);
  // About two faces per occupied cell on a surface: cell = sqrt(2 area / faces).
  double cell = std::sqrt(2.0 * area / static_cast<double>(max_faces));
  TriangleMesh out;
  for (int attempt = 0; attempt < 12; ++attempt) {
    out = TriangleMesh();
    std::vector<Eigen::Vector3d> sum;
    std::vector<cv::Scalar> color_sum;
    std::vector<int> count;
    std::unordered_map<std::uint64_t, int> cluster_of_cell;
    std::vector<int> cluster(mesh.vertices.size());
    for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
      const Eigen::Vector3d g = ((mesh.vertices[v] - lo) / cell).array().floor();
      const std::uint64_t key = (static_cast<std::uint64_t>(g.x()) & 0x1fffff) |
                                ((static_cast<std::uint64_t>(g.y()) & 0x1fffff) << 21) |
                                ((static_cast<std::uint64_t>(g.z()) & 0x1fffff) << 42);
      auto [it, inserted] = cluster_of_cell.emplace(key, static_cast<int>(sum.size()));
      if (inserted) {
        sum.push_back(Eigen::Vector3d::Zero());
        count.push_back(0);
        if (with_colors) color_sum.push_back(cv::Scalar::all(0));
      }
      cluster[v] = it->second;
      sum[it->second] += mesh.vertices[v];
      ++count[it->second];
      if (with_colors) color_sum[it->second] += (*colors)[v];
    }
    std::unordered_set<std::uint64_t> seen;
    std::vector<int> used(sum.size(), -1);
    for (const auto& f : mesh.faces) {
      const int a = cluster[f[0]], b = cluster[f[1]], c = cluster[f[2]];
      if (a == b || b == c || a == c) continue;
      std::array<std::uint64_t, 3> key{std::uint64_t(a), std::uint64_t(b), std::uint64_t(c)};
      std::sort(key.begin(), key.end());
      if (!seen.insert((key[0] << 42) ^ (key[1] << 21) ^ key[2]).second) continue;
      std::array<int, 3> face{};
      const int corners[3] = {a, b, c};
      for (int k = 0; k < 3; ++k) {
        int& index = used[corners[k]];
        if (index < 0) {
          index = static_cast<int>(out.vertices.size());
          out.vertices.push_back(sum[corners[k]] / count[corners[k]]);
        }
        face[k] = index;
      }
      out.faces.push_back(face);
    }
    if (with_colors) {
      out_colors->assign(out.vertices.size(), cv::Scalar::all(0));
      for (std::size_t k = 0; k < used.size(); ++k)
        if (used[k] >= 0) (*out_colors)[used[k]] = color_sum[k] * (1.0 / count[k]);
    }
    if (out.faces.size() <= max_faces) break;
    cell *= std::sqrt(static_cast<double>(out.faces.size()) / max_faces) * 1.05;
  }
  return out;
}

Scene3D::Scene3D(std::string name, Scene3DBudget budget) : name_(std::move(name)), budget_(budget) {}

void Scene3D::AddMesh(const std::string& layer, const TriangleMesh& mesh, const LayerStyle& style,
                      const std::vector<cv::Scalar>& vertex_colors) {
  if (mesh.faces.empty()) return;
  Require(vertex_colors.empty() || vertex_colors.size() == mesh.vertices.size(),
          "Scene3D::AddMesh(" + layer + "): one colour per vertex");
  std::vector<cv::Scalar> colors;
  const TriangleMesh shown = DecimateForDisplay(mesh, budget_.max_mesh_faces,
                                                vertex_colors.empty() ? nullptr : &vertex_colors, &colors);
  Json j = BaseLayer(layer, "mesh", style);
  EncodePositions(shown.vertices, &j);
  std::vector<std::uint32_t> indices;
  indices.reserve(shown.faces.size() * 3);
  for (const auto& f : shown.faces)
    for (const int v : f) indices.push_back(static_cast<std::uint32_t>(v));
  EncodeIndices(indices, shown.vertices.size(), &j);
  if (!vertex_colors.empty()) EncodeColors(colors, &j);
  j["faces"] = shown.faces.size();
  j["faces_full"] = mesh.faces.size();
  layers_.push_back(std::move(j));
}

void Scene3D::AddPoints(const std::string& layer, const std::vector<Eigen::Vector3d>& points, double size_m,
                        const LayerStyle& style, const std::vector<cv::Scalar>& point_colors) {
  if (points.empty()) return;
  Require(point_colors.empty() || point_colors.size() == points.size(),
          "Scene3D::AddPoints(" + layer + "): one colour per point");
  const std::size_t stride = std::max<std::size_t>(1, (points.size() + budget_.max_points - 1) / budget_.max_points);
  std::vector<Eigen::Vector3d> shown;
  std::vector<cv::Scalar> colors;
  for (std::size_t i = 0; i < points.size(); i += stride) {
    shown.push_back(points[i]);
    if (!point_colors.empty()) colors.push_back(point_colors[i]);
  }
  Json j = BaseLayer(layer, "points", style);
  EncodePositions(shown, &j);
  if (!colors.empty()) EncodeColors(colors, &j);
  j["size"] = size_m;
  j["points_full"] = points.size();
  layers_.push_back(std::move(j));
}

void Scene3D::AddPolylines(const std::string& layer, const std::vector<std::vector<Eigen::Vector3d>>& polylines,
                           const LayerStyle& style, bool closed) {
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> segments;
  for (const auto& line : polylines) {
    for (std::size_t i = 1; i < line.size(); ++i) segments.emplace_back(line[i - 1], line[i]);
    if (closed && line.size() > 2) segments.emplace_back(line.back(), line.front());
  }
  AddSegments(layer, segments, style);
}

void Scene3D::AddSegments(const std::string& layer,
                          const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& segments,
                          const LayerStyle& style) {
  if (segments.empty()) return;
  std::vector<Eigen::Vector3d> points;
  std::vector<std::uint32_t> indices;
  for (const auto& [a, b] : segments) {
    indices.push_back(static_cast<std::uint32_t>(points.size()));
    points.push_back(a);
    indices.push_back(static_cast<std::uint32_t>(points.size()));
    points.push_back(b);
  }
  Json j = BaseLayer(layer, "lines", style);
  EncodePositions(points, &j);
  EncodeIndices(indices, points.size(), &j);
  layers_.push_back(std::move(j));
}

void Scene3D::AddMarkers(const std::string& layer, const std::vector<Eigen::Vector3d>& centers, double radius_m,
                         const LayerStyle& style, const std::vector<std::string>& labels) {
  if (centers.empty()) return;
  Require(labels.empty() || labels.size() == centers.size(), "Scene3D::AddMarkers(" + layer + "): one label per marker");
  Json j = BaseLayer(layer, "markers", style);
  Json list = Json::array();
  for (const auto& c : centers) list.push_back(Vec(c));
  j["centers"] = list;
  j["radius"] = radius_m;
  if (!labels.empty()) j["labels"] = labels;
  layers_.push_back(std::move(j));
}

void Scene3D::AddArrows(const std::string& layer, const std::vector<Eigen::Vector3d>& origins,
                        const std::vector<Eigen::Vector3d>& directions, double length_m, const LayerStyle& style) {
  if (origins.empty()) return;
  Require(origins.size() == directions.size(), "Scene3D::AddArrows(" + layer + "): one direction per origin");
  Json j = BaseLayer(layer, "arrows", style);
  Json o = Json::array(), d = Json::array();
  for (std::size_t i = 0; i < origins.size(); ++i) {
    if (!(directions[i].norm() > 0)) continue;
    o.push_back(Vec(origins[i]));
    d.push_back(Vec(directions[i].normalized()));
  }
  j["origins"] = o;
  j["directions"] = d;
  j["length"] = length_m;
  layers_.push_back(std::move(j));
}

void Scene3D::SetColorBar(const std::string& title, double min, double max, const std::string& unit) {
  Json stops = Json::array();
  for (int k = 0; k <= 8; ++k) stops.push_back(Hex(colors::Ramp(k / 8.0)));
  colorbar_ = {{"title", title}, {"min", min}, {"max", max}, {"unit", unit}, {"stops", stops}};
}

Json Scene3D::ToJson() const {
  Json j = {{"name", name_}, {"layers", layers_}};
  if (!colorbar_.is_null()) j["colorbar"] = colorbar_;
  return j;
}

}  // namespace fvg
