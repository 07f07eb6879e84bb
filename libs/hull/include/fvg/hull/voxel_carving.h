#pragma once
// Voxel carving baseline: a dense grid over the bounding box, each grid point tested with the
// same point-in-visual-hull test as the sphere methods (fvg::VisualHullTest, same outside-image
// policy and sub-pixel silhouette boundary), and the boundary between occupied and empty grid
// points extracted by marching tetrahedra (each grid cube split into the six tetrahedra of its
// Kuhn triangulation, so the surface is a closed 2-manifold without the ambiguous cases of
// marching cubes). Each surface vertex is placed on the hull along its grid edge by bisection
// of the same inside test (`refine_steps` halvings of the edge; 0 = the edge midpoint).
// Cost: resolution^3 grid tests plus (surface vertices ~ resolution^2) x refine_steps tests,
// in parallel over grid slices and vertices (docs/exact-hull.md has the measured scaling).
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "fvg/hull/exact_hull.h"
#include "fvg/io/mesh_io.h"
#include "fvg/recon/visual_hull_test.h"

namespace fvg {

class Progress;

struct VoxelCarvingOptions {
  int resolution = 128;   // grid points along the box's longest side
  // Bisection steps per surface vertex along its grid edge (0: the midpoint). 10 steps put a
  // vertex within voxel / 2048 of the hull's boundary on that edge (0.6 um for a 15 cm box at
  // 128^3), far below a pixel.
  int refine_steps = 10;
  int num_threads = 0;    // grid slices and surface vertices in parallel (0 = all hardware threads)
  // Progress with rate and eta on stderr (fvg::Progress) when carving runs over a second: per
  // grid slab, then per surface vertex.
  bool progress = true;
  bool Check(std::string* why = nullptr) const;
};

struct VoxelCarvingSummary {
  int nx = 0, ny = 0, nz = 0;       // grid points per axis (including an empty border layer)
  double voxel_size = 0.0;          // m
  std::size_t occupied = 0;         // grid points inside the hull
  double occupied_volume = 0.0;     // occupied * voxel_size^3
  double mesh_volume = 0.0;         // of the extracted surface
  std::size_t num_vertices = 0, num_faces = 0;
  std::uint64_t projections = 0;    // point-in-view projections
  double time_ms = 0.0;
  bool closed = false;
  std::string message;
};

// Carves the box with `hull`; returns the surface (empty mesh when nothing is occupied; the
// summary says so). Throws fvg::Error on invalid options or box.
TriangleMesh CarveVoxels(const VisualHullTest& hull, const AxisBox& box, const VoxelCarvingOptions& options = {},
                         VoxelCarvingSummary* summary = nullptr);

// Marching tetrahedra on an occupancy grid (x fastest): grid point (i, j, k) is at
// origin + spacing * (i, j, k). `refine(a, b)` (optional) returns the surface point on the segment
// from inside point a to outside point b; default the midpoint. It is called once per surface
// vertex, from up to `num_threads` threads at once (0 = all) when num_threads != 1. The grid's
// outer layer should be empty for a closed surface. `progress` (optional) counts the surface
// vertices as they are placed (its total is set to their number).
TriangleMesh MarchingTetrahedra(const std::vector<std::uint8_t>& occupancy, int nx, int ny, int nz,
                                const Eigen::Vector3d& origin, double spacing,
                                const std::function<Eigen::Vector3d(const Eigen::Vector3d&, const Eigen::Vector3d&)>& refine = {},
                                int num_threads = 1, Progress* progress = nullptr);

}  // namespace fvg
