#pragma once
// Cube-sphere grid (docs/sphere-grid.md): the unit sphere sampled at the centres of an N x N
// equiangular grid on each of the cube's 6 faces, ns = 6 N^2 points with near-uniform spacing.
// Every point has its ring of 8 neighbours, listed in cyclic (counter-clockwise seen from
// outside) order; the 24 points at the 8 cube corners (3 per corner) have 7, the ring's last
// entry being -1.
//
// Grid index of a point: face * N^2 + row * N + column, face in 0..5 = +X, -X, +Y, -Y, +Z, -Z.
// Indices, directions and neighbours depend on N only, so a consumer that reads points with
// their grid_index (e.g. from surface.ply) rebuilds the topology with MakeCubeSphereTopology(N).
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "fvg/core/surface.h"

namespace fvg {

// Points per face edge for about `ns` points: round(sqrt(ns / 6)), at least 2.
int CubeSphereResolutionForCount(int ns);

// Builds the topology for N points per face edge (N >= 2): directions (unit), neighbours,
// grid_resolution = N. Throws fvg::Error for N < 2 or N > 4096.
SurfaceTopology MakeCubeSphereTopology(int grid_resolution);
// Shared, cached per N (the topology is immutable).
std::shared_ptr<const SurfaceTopology> MakeSharedCubeSphereTopology(int grid_resolution);

struct CubeSphereCell {
  int face = 0;    // 0..5 = +X, -X, +Y, -Y, +Z, -Z
  int row = 0;     // 0..N-1 along the face's second axis
  int column = 0;  // 0..N-1 along the face's first axis
};
CubeSphereCell CubeSphereCellFromIndex(int index, int grid_resolution);
int CubeSphereIndex(const CubeSphereCell& cell, int grid_resolution);
// Unit direction of a cell's centre.
Eigen::Vector3d CubeSphereDirection(const CubeSphereCell& cell, int grid_resolution);
// Index of the cell whose centre is nearest (in grid coordinates) to a direction.
int CubeSphereIndexFromDirection(const Eigen::Vector3d& direction, int grid_resolution);

// The union of `grid_count` copies of MakeCubeSphereTopology(N) (one per centre of a merged
// surface): block b holds indices b * 6 N^2 + grid index, its rings stay inside the block.
SurfaceTopology MakeCubeSphereBlocks(int grid_resolution, int grid_count);

// Rings across the seams of a merged surface: in a copy of `blocks`, a ring entry of a fixed
// point that is not fixed itself is replaced by the nearest fixed point of another block within
// `reach` x the local grid spacing (|p - centre| x pi / (2 N)), when there is one and it is not in
// the ring already. `centers[b]` is block b's centre. Deterministic: the same positions and
// states give the same topology (surface.ply readers rebuild it).
SurfaceTopology StitchCubeSphereBlocks(const SurfaceTopology& blocks, const std::vector<Eigen::Vector3d>& centers,
                                       const std::vector<Eigen::Vector3d>& positions,
                                       const std::vector<PointState>& states, double reach = 2.0);

// Outward unit normal at point `index` from the positions of its ring (cross products of
// consecutive ring vectors), using only neighbours whose `usable[j]` is true (all when empty);
// falls back to `fallback` when fewer than two usable consecutive neighbours exist. The normal
// is oriented to agree with the grid direction (outward for a star-shaped surface).
Eigen::Vector3d GridNormal(const SurfaceTopology& topology, const std::vector<Eigen::Vector3d>& positions,
                           int index, const std::vector<bool>& usable, const Eigen::Vector3d& fallback);

}  // namespace fvg
