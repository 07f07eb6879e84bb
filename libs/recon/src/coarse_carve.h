#pragma once
// Internal: a coarse voxel carve of the visual hull inside a box, shared by the centre search
// (deepest point), the coverage centres of non-star-shaped hulls and the silhouette
// consistency check.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <vector>

#include "fvg/recon/visual_hull_test.h"

namespace fvg::recon_detail {

struct VoxelBox {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // centre of voxel (0, 0, 0)
  double step = 0.0;                                 // voxel edge (m)
  int nx = 0, ny = 0, nz = 0;
  std::size_t size() const { return static_cast<std::size_t>(nx) * ny * nz; }
  std::size_t Index(int x, int y, int z) const {
    return (static_cast<std::size_t>(z) * ny + y) * nx + x;
  }
  Eigen::Vector3d Center(int x, int y, int z) const { return origin + step * Eigen::Vector3d(x, y, z); }
  Eigen::Vector3d Center(std::size_t index) const {
    const int x = static_cast<int>(index % nx);
    const int y = static_cast<int>((index / nx) % ny);
    const int z = static_cast<int>(index / (static_cast<std::size_t>(nx) * ny));
    return Center(x, y, z);
  }
};

// Cubic voxels covering [lo, hi], `resolution` voxels along the longest side.
VoxelBox MakeVoxelBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int resolution);

struct CoarseCarve {
  VoxelBox box;
  // Inside distance at each voxel centre (InsideDepth), metres; negative outside.
  std::vector<float> depth_m;
  // Conservative exclusion (with_exclusions): a view excludes a voxel when the voxel's bounding
  // sphere projects wholly outside its silhouette, so every voxel that meets the hull keeps
  // excluded_by == 0. first_excluder: the lowest excluding view (valid when excluded_by > 0).
  std::vector<std::uint8_t> excluded_by;  // capped at 255
  std::vector<std::uint16_t> first_excluder;
  std::vector<std::uint8_t> seen_by;      // views whose image holds the voxel centre (capped)
  bool Inside(std::size_t i) const { return depth_m[i] > 0.0f; }
};

// inside_only (without exclusions): depth_m exact where it is > 0 (the voxel is inside); outside
// voxels stop at the first view or bound that carves them, so their depth_m is only some
// value <= 0.
CoarseCarve CarveCoarse(const VisualHullTest& hull, const VoxelBox& box, bool with_exclusions,
                        bool inside_only = false);

// Inside distance of a point: the smallest over the views that see it of (distance of its
// projection to the silhouette outline) x depth / focal length, i.e. the radius (m) of a ball
// around the point that projects inside every silhouette to first order; also bounded by the
// support plane. Negative outside (the largest violation), -inf where the hull test says no
// view sees it.
double InsideDepth(const VisualHullTest& hull, const Eigen::Vector3d& point);

// Pattern search (axes and diagonals, halving steps) for a local maximum of InsideDepth from
// `start`, never moving farther than `max_travel` from it. Returns the point and its depth.
Eigen::Vector3d ClimbInsideDepth(const VisualHullTest& hull, const Eigen::Vector3d& start, double initial_step,
                                 double min_step, double max_travel, double* depth);

// How far the straight segment from `from` toward `to` stays inside the hull: an inside march
// with steps certified by every view's distance field, and probe steps of `probe_px`
// pixel-equivalents where nothing is certified. Returns the distance from `from` of the first
// probe found outside (0 when `from` is outside), or +inf when the whole segment is inside.
// Gaps thinner than a probe step can be stepped over.
double InsideRun(const VisualHullTest& hull, const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                 double probe_px = 1.0, std::uint64_t* projections = nullptr);
inline bool SegmentInsideHull(const VisualHullTest& hull, const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                              double probe_px = 1.0, std::uint64_t* projections = nullptr) {
  return InsideRun(hull, from, to, probe_px, projections) == std::numeric_limits<double>::infinity();
}

}  // namespace fvg::recon_detail
