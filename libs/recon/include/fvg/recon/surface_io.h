#pragma once
// surface.ply of the sphere methods (docs/reconstruction.md): one vertex per fixed point (lost and
// unfinished points are left out unless asked) with x, y, z, nx, ny, nz and int properties
// grid_index (cube-sphere index, see sphere_grid.h), state (fvg::PointState as int) and
// grid_resolution (N, the same on every vertex, so the file alone rebuilds the topology). A surface
// merged from several centres (fvg/recon/multi_center.h) adds int grid_count (the number of grids)
// and double center_x, center_y, center_z (the centre of the point's grid); grid_index then runs
// over the union of the grids.
#include <filesystem>
#include <memory>
#include <vector>

#include "fvg/core/json.h"
#include "fvg/core/surface.h"
#include "fvg/io/mesh_io.h"

namespace fvg {

PointCloud SnapshotToPointCloud(const SurfaceSnapshot& snapshot, bool include_unfixed = false);
void WriteSurfacePly(const std::filesystem::path& path, const SurfaceSnapshot& snapshot,
                     bool include_unfixed = false);

// Reads a surface.ply written above back into a full-grid snapshot: topology rebuilt from
// grid_resolution (and grid_count, stitched across the seams as the writer's final snapshot),
// points absent from the file marked kLost at their centre (centre: given, the first grid's, or
// the mean of the points when nullptr). Throws fvg::Error when grid_index/grid_resolution are
// missing or out of range.
std::shared_ptr<SurfaceSnapshot> ReadSurfacePly(const std::filesystem::path& path,
                                                const Eigen::Vector3d* center = nullptr);

// The sphere methods' surface as a triangle mesh (surface_mesh.ply beside surface.ply): the
// cube-sphere grid is the connectivity, the fixed points are the vertices. Each quad of four
// neighbouring grid points is split along its shorter diagonal; at each of the cube's 8 corners
// three points form one triangle. A quad with one point that is not fixed keeps the triangle of
// the other three; faces touching more such points are left out, so lost points leave holes,
// which the summary counts. With every point fixed the mesh is closed (genus 0) and embedded:
// every vertex lies on its grid ray from the centre, so each triangle lies in the cone of its
// spherical cell and no two triangles cross.
struct SurfaceMeshSummary {
  std::size_t vertices = 0;
  std::size_t faces = 0;
  std::size_t points_not_fixed = 0;  // grid points without a vertex (lost or unfinished)
  std::size_t boundary_edges = 0;    // edges with one face
  std::size_t holes = 0;             // connected loops of boundary edges
  bool closed = false;
  Json ToJson() const;
};
// A snapshot of several centres (SurfaceTopology::grid_count > 1) is meshed block by block: each
// centre's patch on its own grid, the seams between patches left open (counted in `holes`).
// `vertex_grid_index` (optional) receives the grid index of every vertex. Throws fvg::Error when
// the snapshot has no cube-sphere topology.
TriangleMesh SnapshotToMesh(const SurfaceSnapshot& snapshot, SurfaceMeshSummary* summary = nullptr,
                            std::vector<int>* vertex_grid_index = nullptr);
// SnapshotToMesh written as binary PLY (WriteMesh), atomically, also when it has no face (every
// point lost); returns its summary.
SurfaceMeshSummary WriteSurfaceMeshPly(const std::filesystem::path& path, const SurfaceSnapshot& snapshot);

}  // namespace fvg
