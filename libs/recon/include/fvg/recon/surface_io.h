#pragma once
// surface.ply of the sphere methods (SPEC "Interfaces"): one vertex per fixed point (lost and
// unfinished points are left out unless asked) with x, y, z, nx, ny, nz and int properties
// grid_index (cube-sphere index, see sphere_grid.h), state (fvg::PointState as int) and
// grid_resolution (N, the same on every vertex, so the file alone rebuilds the topology). A surface
// merged from several centres (fvg/recon/multi_center.h) adds int grid_count (the number of grids)
// and double center_x, center_y, center_z (the centre of the point's grid); grid_index then runs
// over the union of the grids.
#include <filesystem>
#include <memory>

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

}  // namespace fvg
