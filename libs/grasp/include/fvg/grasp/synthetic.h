#pragma once
// Surfaces with known truth for tests, benchmarks and replays: analytic star-shaped shapes
// sampled radially along the grid directions from a centre (exactly what sphere compression
// converges to), and sequences of snapshots that imitate the compression (a spherical front of
// shrinking radius; a point is fixed once the front reaches its surface radius).
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "fvg/core/surface.h"

namespace fvg {

// A convex shape centred at the origin of its own frame (translated by `center`).
struct AnalyticShape {
  enum class Kind { kSphere, kEllipsoid, kSmoothPrism };
  Kind kind = Kind::kSphere;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.05;                                     // sphere
  Eigen::Vector3d semi_axes = Eigen::Vector3d(0.06, 0.04, 0.03);  // ellipsoid
  // Smooth prism: square cross-section |x|, |y| <= half_width with vertical edges rounded by
  // edge_radius, |z| <= half_height.
  double half_width = 0.04;
  double edge_radius = 0.012;
  double half_height = 0.06;

  static AnalyticShape Sphere(const Eigen::Vector3d& center, double radius);
  static AnalyticShape Ellipsoid(const Eigen::Vector3d& center, const Eigen::Vector3d& semi_axes);
  static AnalyticShape SmoothPrism(const Eigen::Vector3d& center, double half_width, double edge_radius,
                                   double half_height);

  bool Contains(const Eigen::Vector3d& point) const;
  // Distance from the centre to the surface along the unit direction `direction`.
  double RadialDistance(const Eigen::Vector3d& direction) const;
  // Outward unit normal at a surface point.
  Eigen::Vector3d Normal(const Eigen::Vector3d& surface_point) const;
  // Largest distance from the centre to the surface.
  double MaxRadius() const;
};

// Cube-sphere grid topology with N points per face edge (from fvg_recon's sphere grid).
std::shared_ptr<const SurfaceTopology> MakeSphereGridTopology(int grid_resolution);

// Topology for arbitrary points: directions (p - center) normalised and, as ring, the 8 nearest
// other points (kd-tree, in space), ordered by angle about the direction. grid_resolution = 0.
std::shared_ptr<const SurfaceTopology> MakeKnnTopology(const std::vector<Eigen::Vector3d>& points,
                                                       const Eigen::Vector3d& center);

// The converged surface of `shape` on the grid: every point fixed at its radial distance.
// With `analytic_normals`, snapshot.normals holds the shape's normals; otherwise it is empty.
SurfaceSnapshot SampleShapeSnapshot(const AnalyticShape& shape, std::shared_ptr<const SurfaceTopology> topology,
                                    bool analytic_normals = false);

// A compression sequence toward `final_snapshot` (its positions define the surface radii):
// steps + 1 snapshots (iterations 0..steps) with the front at radii linearly from
// `initial_radius` down to the smallest surface radius, the last one equal to final_snapshot
// (final = true). Snapshot 0 is the full sphere of radius initial_radius. Normals are left empty (the planner estimates them).
std::vector<SurfaceSnapshot> MakeCompressionSequence(const SurfaceSnapshot& final_snapshot, double initial_radius,
                                                     int steps);

}  // namespace fvg
