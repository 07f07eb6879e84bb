#include "fvg/sim/objects.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <numbers>
#include <cmath>
#include <filesystem>

#include "fvg/core/error.h"
#include "fvg/core/limits.h"

namespace fvg {
namespace {

// Adds a polygon prism (CCW polygon in xy, from z = 0 to z = height) with fan caps.
TriangleMesh MakePrism(const std::vector<Eigen::Vector2d>& polygon, double height) {
  TriangleMesh mesh;
  const int m = static_cast<int>(polygon.size());
  for (const auto& p : polygon) mesh.vertices.emplace_back(p.x(), p.y(), 0.0);
  for (const auto& p : polygon) mesh.vertices.emplace_back(p.x(), p.y(), height);
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const auto& p : polygon) centroid += p;
  centroid /= m;
  const int bottom_center = static_cast<int>(mesh.vertices.size());
  mesh.vertices.emplace_back(centroid.x(), centroid.y(), 0.0);
  const int top_center = bottom_center + 1;
  mesh.vertices.emplace_back(centroid.x(), centroid.y(), height);
  for (int i = 0; i < m; ++i) {
    const int j = (i + 1) % m;
    const int a = i, b = j, c = m + j, d = m + i;
    mesh.faces.push_back({a, b, c});
    mesh.faces.push_back({a, c, d});
    mesh.faces.push_back({top_center, m + i, m + j});
    mesh.faces.push_back({bottom_center, j, i});
  }
  return mesh;
}

double SmoothStep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

}  // namespace

bool ObjectOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (resolution < 8 || resolution > 4096) return fail("resolution must be in [8, 4096]");
  if (!(std::isfinite(scale) && scale > 0)) return fail("scale must be a positive number");
  if (!std::isfinite(yaw_deg)) return fail("yaw must be finite");
  if (!offset_xy.allFinite()) return fail("offset must be finite");
  return true;
}

std::vector<std::string> BuiltinObjectNames() {
  return {"sphere", "ellipsoid", "cylinder", "smooth-prism", "bottle", "torus", "cube"};
}

bool IsBuiltinObject(const std::string& name) {
  const auto names = BuiltinObjectNames();
  return std::find(names.begin(), names.end(), name) != names.end();
}

TriangleMesh MakeRevolutionMesh(const std::vector<Eigen::Vector2d>& profile_in, int segments) {
  Require(profile_in.size() >= 2, "MakeRevolutionMesh: the profile needs at least two points");
  Require(segments >= 3, "MakeRevolutionMesh: at least 3 segments");
  // Close open ends with a flat cap: a pole on the axis at the end's height.
  std::vector<Eigen::Vector2d> profile = profile_in;
  if (profile.front().x() > 0) profile.insert(profile.begin(), {0.0, profile.front().y()});
  if (profile.back().x() > 0) profile.push_back({0.0, profile.back().y()});

  TriangleMesh mesh;
  // ring[k][j]: vertex index of profile point k at azimuth j (poles: one vertex).
  std::vector<std::vector<int>> ring(profile.size());
  for (std::size_t k = 0; k < profile.size(); ++k) {
    const double r = profile[k].x(), z = profile[k].y();
    Require(r >= 0 && std::isfinite(r) && std::isfinite(z),
            "MakeRevolutionMesh: profile radii must be finite and >= 0");
    if (r == 0.0) {
      ring[k].assign(segments, static_cast<int>(mesh.vertices.size()));
      mesh.vertices.emplace_back(0.0, 0.0, z);
    } else {
      for (int j = 0; j < segments; ++j) {
        const double phi = 2.0 * std::numbers::pi * j / segments;
        ring[k].push_back(static_cast<int>(mesh.vertices.size()));
        mesh.vertices.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
      }
    }
  }
  for (std::size_t k = 0; k + 1 < profile.size(); ++k) {
    for (int j = 0; j < segments; ++j) {
      const int jn = (j + 1) % segments;
      const int a = ring[k][j], b = ring[k][jn], c = ring[k + 1][jn], d = ring[k + 1][j];
      if (a != b) mesh.faces.push_back({a, b, c});  // skipped where ring k is a pole
      if (c != d) mesh.faces.push_back({a, c, d});  // skipped where ring k+1 is a pole
    }
  }
  return mesh;
}

TriangleMesh MakeSphereMesh(double radius, int segments) {
  Require(radius > 0, "MakeSphereMesh: radius must be positive");
  const int rings = std::max(2, segments / 2);
  std::vector<Eigen::Vector2d> profile;
  for (int i = 0; i <= rings; ++i) {
    const double theta = std::numbers::pi * (1.0 - static_cast<double>(i) / rings);  // from the south pole
    const double r = (i == 0 || i == rings) ? 0.0 : radius * std::sin(theta);
    profile.emplace_back(r, radius * std::cos(theta));
  }
  return MakeRevolutionMesh(profile, segments);
}

TriangleMesh MakeEllipsoidMesh(const Eigen::Vector3d& semi_axes, int segments) {
  Require((semi_axes.array() > 0).all(), "MakeEllipsoidMesh: semi-axes must be positive");
  TriangleMesh mesh = MakeSphereMesh(1.0, segments);
  for (auto& v : mesh.vertices) v = v.cwiseProduct(semi_axes);
  return mesh;
}

TriangleMesh MakeCylinderMesh(double radius, double height, int segments) {
  Require(radius > 0 && height > 0, "MakeCylinderMesh: radius and height must be positive");
  return MakeRevolutionMesh({{0.0, 0.0}, {radius, 0.0}, {radius, height}, {0.0, height}},
                            segments);
}

TriangleMesh MakeSmoothPrismMesh(double half_side, double corner_radius, double height,
                                 int segments_per_corner) {
  Require(half_side > 0 && height > 0, "MakeSmoothPrismMesh: sizes must be positive");
  Require(corner_radius >= 0 && corner_radius < half_side,
          "MakeSmoothPrismMesh: corner radius must be in [0, half_side)");
  Require(segments_per_corner >= 1, "MakeSmoothPrismMesh: at least one segment per corner");
  std::vector<Eigen::Vector2d> polygon;
  const double inner = half_side - corner_radius;
  const Eigen::Vector2d centers[4] = {{inner, inner}, {-inner, inner}, {-inner, -inner},
                                      {inner, -inner}};
  for (int k = 0; k < 4; ++k) {
    if (corner_radius == 0.0) {  // sharp corner: one vertex
      polygon.push_back(centers[k]);
      continue;
    }
    for (int s = 0; s <= segments_per_corner; ++s) {
      const double angle = std::numbers::pi / 2.0 * (k + static_cast<double>(s) / segments_per_corner);
      polygon.push_back(centers[k] + corner_radius * Eigen::Vector2d(std::cos(angle), std::sin(angle)));
    }
  }
  return MakePrism(polygon, height);
}

TriangleMesh MakeBoxMesh(const Eigen::Vector3d& size) {
  Require((size.array() > 0).all(), "MakeBoxMesh: sizes must be positive");
  const double hx = size.x() / 2, hy = size.y() / 2;
  return MakePrism({{hx, -hy}, {hx, hy}, {-hx, hy}, {-hx, -hy}}, size.z());
}

TriangleMesh MakeBottleMesh(double height, int segments) {
  Require(height > 0, "MakeBottleMesh: height must be positive");
  // Profile for a 0.20 m bottle, scaled to `height`.
  const double s = height / 0.20;
  const int shoulder_steps = std::max(4, segments / 8);
  std::vector<Eigen::Vector2d> profile;
  profile.emplace_back(0.0, 0.0);
  profile.emplace_back(0.031, 0.0);
  profile.emplace_back(0.0345, 0.0015);
  profile.emplace_back(0.035, 0.005);
  profile.emplace_back(0.035, 0.110);
  for (int i = 1; i <= shoulder_steps; ++i) {  // smooth shoulder from body to neck
    const double t = static_cast<double>(i) / shoulder_steps;
    profile.emplace_back(0.035 + (0.013 - 0.035) * SmoothStep(t), 0.110 + 0.040 * t);
  }
  profile.emplace_back(0.013, 0.188);
  profile.emplace_back(0.015, 0.190);
  profile.emplace_back(0.015, 0.200);
  profile.emplace_back(0.0, 0.200);
  for (auto& p : profile) p *= s;
  return MakeRevolutionMesh(profile, segments);
}

TriangleMesh MakeTorusMesh(double major_radius, double minor_radius, int major_segments,
                           int minor_segments) {
  Require(major_radius > minor_radius && minor_radius > 0,
          "MakeTorusMesh: need major radius > minor radius > 0");
  Require(major_segments >= 3 && minor_segments >= 3, "MakeTorusMesh: at least 3 segments");
  TriangleMesh mesh;
  for (int i = 0; i < major_segments; ++i) {
    const double u = 2.0 * std::numbers::pi * i / major_segments;
    for (int j = 0; j < minor_segments; ++j) {
      const double v = 2.0 * std::numbers::pi * j / minor_segments;
      const double r = major_radius + minor_radius * std::cos(v);
      mesh.vertices.emplace_back(r * std::cos(u), r * std::sin(u), minor_radius * std::sin(v));
    }
  }
  auto index = [&](int i, int j) {
    return (i % major_segments) * minor_segments + (j % minor_segments);
  };
  for (int i = 0; i < major_segments; ++i) {
    for (int j = 0; j < minor_segments; ++j) {
      const int a = index(i, j), b = index(i + 1, j), c = index(i + 1, j + 1), d = index(i, j + 1);
      mesh.faces.push_back({a, b, c});
      mesh.faces.push_back({a, c, d});
    }
  }
  return mesh;
}

void PlaceOnTable(TriangleMesh* mesh, const ObjectOptions& options, bool center_xy) {
  Require(mesh != nullptr && !mesh->vertices.empty(), "PlaceOnTable: empty mesh");
  const double yaw = options.yaw_deg * std::numbers::pi / 180.0;
  const Eigen::Matrix3d rotation =
      Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (auto& v : mesh->vertices) v = rotation * (options.scale * v);
  Eigen::Vector3d lo = mesh->vertices.front(), hi = lo;
  for (const auto& v : mesh->vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  Eigen::Vector3d shift(options.offset_xy.x(), options.offset_xy.y(), -lo.z());
  if (center_xy) shift.head<2>() -= 0.5 * (lo.head<2>() + hi.head<2>());
  for (auto& v : mesh->vertices) v += shift;
}

TriangleMesh MakeObject(const std::string& name, const ObjectOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw Error("object options: " + why);
  const int n = options.resolution;
  TriangleMesh mesh;
  if (name == "sphere") {
    mesh = MakeSphereMesh(0.05, n);
  } else if (name == "ellipsoid") {
    mesh = MakeEllipsoidMesh({0.06, 0.04, 0.05}, n);
  } else if (name == "cylinder") {
    mesh = MakeCylinderMesh(0.04, 0.12, n);
  } else if (name == "smooth-prism") {
    mesh = MakeSmoothPrismMesh(0.04, 0.015, 0.12, std::max(2, n / 8));
  } else if (name == "bottle") {
    mesh = MakeBottleMesh(0.20, n);
  } else if (name == "torus") {
    mesh = MakeTorusMesh(0.05, 0.02, n, std::max(8, n / 2));
  } else if (name == "cube") {
    mesh = MakeBoxMesh({0.08, 0.08, 0.08});
  } else {
    if (!std::filesystem::exists(name)) {
      std::string names;
      for (const auto& b : BuiltinObjectNames()) names += (names.empty() ? "" : ", ") + b;
      throw Error("object '" + name + "': neither a built-in shape (" + names +
                  ") nor an existing mesh file");
    }
    mesh = ReadMesh(name);
  }
  PlaceOnTable(&mesh, options, IsBuiltinObject(name) || options.center_mesh_file_xy);
  // Scale and offset may carry a mesh beyond the coordinates the kernels handle.
  const double extent = std::max(mesh.BoundingMin().cwiseAbs().maxCoeff(), mesh.BoundingMax().cwiseAbs().maxCoeff());
  if (!(extent <= kMaxCoordinate))
    throw Error("object '" + name + "': placed with --scale/--offset it reaches coordinate " + std::to_string(extent) +
                ", beyond " + std::to_string(static_cast<long long>(kMaxCoordinate)) + " (the largest fvg accepts)");
  return mesh;
}

}  // namespace fvg
