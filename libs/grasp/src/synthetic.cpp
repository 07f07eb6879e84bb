#include "fvg/grasp/synthetic.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "fvg/core/error.h"
#include "fvg/grasp/normals.h"
#include "fvg/recon/sphere_grid.h"

namespace fvg {
namespace {

// Signed distance of the 2-D rounded square (half width a, corner radius r) at (x, y).
double RoundedSquareDistance(double x, double y, double a, double r) {
  const double qx = std::abs(x) - (a - r);
  const double qy = std::abs(y) - (a - r);
  const double outside = std::hypot(std::max(qx, 0.0), std::max(qy, 0.0));
  return outside + std::min(std::max(qx, qy), 0.0) - r;
}

}  // namespace

AnalyticShape AnalyticShape::Sphere(const Eigen::Vector3d& center, double radius) {
  AnalyticShape s;
  s.kind = Kind::kSphere;
  s.center = center;
  s.radius = radius;
  return s;
}

AnalyticShape AnalyticShape::Ellipsoid(const Eigen::Vector3d& center, const Eigen::Vector3d& semi_axes) {
  AnalyticShape s;
  s.kind = Kind::kEllipsoid;
  s.center = center;
  s.semi_axes = semi_axes;
  return s;
}

AnalyticShape AnalyticShape::SmoothPrism(const Eigen::Vector3d& center, double half_width, double edge_radius,
                                         double half_height) {
  Require(edge_radius > 0 && edge_radius <= half_width, "smooth prism: 0 < edge_radius <= half_width");
  AnalyticShape s;
  s.kind = Kind::kSmoothPrism;
  s.center = center;
  s.half_width = half_width;
  s.edge_radius = edge_radius;
  s.half_height = half_height;
  return s;
}

bool AnalyticShape::Contains(const Eigen::Vector3d& point) const {
  const Eigen::Vector3d p = point - center;
  switch (kind) {
    case Kind::kSphere: return p.norm() <= radius;
    case Kind::kEllipsoid: return p.cwiseQuotient(semi_axes).squaredNorm() <= 1.0;
    case Kind::kSmoothPrism:
      return std::abs(p.z()) <= half_height && RoundedSquareDistance(p.x(), p.y(), half_width, edge_radius) <= 0.0;
  }
  return false;
}

double AnalyticShape::RadialDistance(const Eigen::Vector3d& direction) const {
  const Eigen::Vector3d d = direction.normalized();
  switch (kind) {
    case Kind::kSphere: return radius;
    case Kind::kEllipsoid: return 1.0 / d.cwiseQuotient(semi_axes).norm();
    case Kind::kSmoothPrism: {
      // Convex and containing the centre: bisection on the inside test.
      double lo = 0.0, hi = MaxRadius() * 1.01;
      for (int i = 0; i < 80; ++i) {
        const double mid = 0.5 * (lo + hi);
        (Contains(center + mid * d) ? lo : hi) = mid;
      }
      return 0.5 * (lo + hi);
    }
  }
  return 0.0;
}

Eigen::Vector3d AnalyticShape::Normal(const Eigen::Vector3d& surface_point) const {
  const Eigen::Vector3d p = surface_point - center;
  switch (kind) {
    case Kind::kSphere: return p.normalized();
    case Kind::kEllipsoid: return p.cwiseQuotient(semi_axes.cwiseProduct(semi_axes)).normalized();
    case Kind::kSmoothPrism: {
      const double side = RoundedSquareDistance(p.x(), p.y(), half_width, edge_radius);
      const double cap = std::abs(p.z()) - half_height;
      if (cap > side) return Eigen::Vector3d(0, 0, p.z() > 0 ? 1.0 : -1.0);
      const double core = half_width - edge_radius;
      const double qx = std::abs(p.x()) - core, qy = std::abs(p.y()) - core;
      Eigen::Vector2d g;
      if (qx > 0 && qy > 0) {
        g = Eigen::Vector2d(qx, qy).normalized();
      } else {
        g = qx > qy ? Eigen::Vector2d(1, 0) : Eigen::Vector2d(0, 1);
      }
      return Eigen::Vector3d(std::copysign(g.x(), p.x()), std::copysign(g.y(), p.y()), 0.0);
    }
  }
  return Eigen::Vector3d::UnitZ();
}

double AnalyticShape::MaxRadius() const {
  switch (kind) {
    case Kind::kSphere: return radius;
    case Kind::kEllipsoid: return semi_axes.maxCoeff();
    case Kind::kSmoothPrism: {
      const double corner = std::sqrt(2.0) * (half_width - edge_radius) + edge_radius;
      return std::hypot(corner, half_height);
    }
  }
  return 0.0;
}

std::shared_ptr<const SurfaceTopology> MakeSphereGridTopology(int grid_resolution) {
  return MakeSharedCubeSphereTopology(grid_resolution);
}

std::shared_ptr<const SurfaceTopology> MakeKnnTopology(const std::vector<Eigen::Vector3d>& points,
                                                       const Eigen::Vector3d& center) {
  auto topology = std::make_shared<SurfaceTopology>();
  const int n = static_cast<int>(points.size());
  topology->directions.resize(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d d = points[i] - center;
    topology->directions[i] = d.norm() > 0 ? Eigen::Vector3d(d.normalized()) : Eigen::Vector3d::UnitZ();
  }
  // Ring: the 8 nearest points in space (kd-tree), ordered by angle about the direction.
  topology->neighbors.assign(n, {-1, -1, -1, -1, -1, -1, -1, -1});
  const std::vector<std::vector<int>> nearest = NearestNeighbors(points, 8);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d& di = topology->directions[i];
    const Eigen::Vector3d e1 = (std::abs(di.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY()).cross(di).normalized();
    const Eigen::Vector3d e2 = di.cross(e1);
    std::vector<std::pair<double, int>> ring;
    for (int j : nearest[i]) {
      const Eigen::Vector3d v = points[j] - points[i];
      ring.emplace_back(std::atan2(v.dot(e2), v.dot(e1)), j);
    }
    std::sort(ring.begin(), ring.end());
    for (std::size_t r = 0; r < ring.size() && r < 8; ++r) topology->neighbors[i][r] = ring[r].second;
  }
  return topology;
}

SurfaceSnapshot SampleShapeSnapshot(const AnalyticShape& shape, std::shared_ptr<const SurfaceTopology> topology,
                                    bool analytic_normals) {
  Require(topology != nullptr, "SampleShapeSnapshot: no topology");
  SurfaceSnapshot snapshot;
  snapshot.center = shape.center;
  snapshot.final = true;
  snapshot.topology = topology;
  const std::size_t n = topology->size();
  snapshot.positions.resize(n);
  snapshot.states.assign(n, PointState::kFixed);
  if (analytic_normals) snapshot.normals.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& d = topology->directions[i];
    snapshot.positions[i] = shape.center + shape.RadialDistance(d) * d;
    if (analytic_normals) snapshot.normals[i] = shape.Normal(snapshot.positions[i]);
  }
  return snapshot;
}

std::vector<SurfaceSnapshot> MakeCompressionSequence(const SurfaceSnapshot& final_snapshot, double initial_radius,
                                                     int steps) {
  Require(steps >= 1, "MakeCompressionSequence: steps >= 1");
  Require(final_snapshot.topology && final_snapshot.topology->size() == final_snapshot.positions.size(),
          "MakeCompressionSequence: snapshot without matching topology");
  const std::size_t n = final_snapshot.positions.size();
  std::vector<double> radii(n);
  double smallest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    const bool lost = !final_snapshot.states.empty() && final_snapshot.states[i] == PointState::kLost;
    radii[i] = lost ? 0.0 : (final_snapshot.positions[i] - final_snapshot.center).norm();
    if (!lost) smallest = std::min(smallest, radii[i]);
  }
  Require(std::isfinite(smallest), "MakeCompressionSequence: no surface point");
  Require(initial_radius >= smallest, "MakeCompressionSequence: the initial sphere is inside the surface");
  std::vector<SurfaceSnapshot> sequence;
  for (int k = 0; k <= steps; ++k) {
    if (k == steps) {
      SurfaceSnapshot last = final_snapshot;
      last.iteration = k;
      last.final = true;
      last.normals.clear();
      sequence.push_back(std::move(last));
      break;
    }
    const double front = initial_radius - (initial_radius - smallest) * k / steps;
    SurfaceSnapshot s;
    s.iteration = k;
    s.final = false;
    s.center = final_snapshot.center;
    s.topology = final_snapshot.topology;
    s.positions.resize(n);
    s.states.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d& d = final_snapshot.topology->directions[i];
      if (radii[i] >= front && radii[i] > 0) {
        s.positions[i] = final_snapshot.positions[i];
        s.states[i] = PointState::kFixed;
      } else {
        s.positions[i] = s.center + front * d;
        s.states[i] = PointState::kMoving;
      }
    }
    sequence.push_back(std::move(s));
  }
  return sequence;
}

}  // namespace fvg
