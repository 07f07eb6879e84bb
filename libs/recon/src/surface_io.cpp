#include "fvg/recon/surface_io.h"

#include "fvg/core/error.h"
#include "fvg/core/limits.h"
#include "fvg/recon/sphere_grid.h"

namespace fvg {

PointCloud SnapshotToPointCloud(const SurfaceSnapshot& snapshot, bool include_unfixed) {
  PointCloud cloud;
  const int n = snapshot.topology ? snapshot.topology->grid_resolution : 0;
  auto& index = cloud.int_properties["grid_index"];
  auto& state = cloud.int_properties["state"];
  auto& resolution = cloud.int_properties["grid_resolution"];
  const bool normals = snapshot.normals.size() == snapshot.positions.size();
  // Merged surfaces (several centres): the number of grids and each point's centre.
  const int grids = snapshot.topology ? snapshot.topology->grid_count : 1;
  const std::size_t per_grid = grids > 0 && snapshot.topology ? snapshot.topology->size() / grids : 0;
  const bool multi = grids > 1 && snapshot.centers.size() == static_cast<std::size_t>(grids);
  for (std::size_t i = 0; i < snapshot.positions.size(); ++i) {
    if (!include_unfixed && snapshot.states[i] != PointState::kFixed) continue;
    cloud.points.push_back(snapshot.positions[i]);
    if (normals) cloud.normals.push_back(snapshot.normals[i]);
    index.push_back(static_cast<int>(i));
    state.push_back(static_cast<int>(snapshot.states[i]));
    resolution.push_back(n);
    if (multi) {
      const Eigen::Vector3d& c = snapshot.centers[i / per_grid];
      cloud.int_properties["grid_count"].push_back(grids);
      cloud.double_properties["center_x"].push_back(c.x());
      cloud.double_properties["center_y"].push_back(c.y());
      cloud.double_properties["center_z"].push_back(c.z());
    }
  }
  return cloud;
}

void WriteSurfacePly(const std::filesystem::path& path, const SurfaceSnapshot& snapshot, bool include_unfixed) {
  WritePointCloudPly(path, SnapshotToPointCloud(snapshot, include_unfixed));
}

std::shared_ptr<SurfaceSnapshot> ReadSurfacePly(const std::filesystem::path& path, const Eigen::Vector3d* center) {
  const PointCloud cloud = ReadPointCloudPly(path);
  const auto index_it = cloud.int_properties.find("grid_index");
  const auto res_it = cloud.int_properties.find("grid_resolution");
  Require(index_it != cloud.int_properties.end(), path.string() + ": no 'grid_index' vertex property");
  Require(res_it != cloud.int_properties.end() && !res_it->second.empty(),
          path.string() + ": no 'grid_resolution' vertex property");
  const int n = res_it->second.front();
  Require(n >= 2 && n <= 4096, path.string() + ": grid_resolution " + std::to_string(n) + " out of range");
  Require(limits::kSpherePoints.Allows(6.0 * n * n),
          path.string() + ": grid_resolution " + std::to_string(n) + ": " + limits::kSpherePoints.Message(6.0 * n * n));
  auto snapshot = std::make_shared<SurfaceSnapshot>();
  const auto count_it = cloud.int_properties.find("grid_count");
  const int grids = count_it != cloud.int_properties.end() && !count_it->second.empty() ? count_it->second.front() : 1;
  Require(grids >= 1 && grids <= 64, path.string() + ": grid_count " + std::to_string(grids) + " out of range");
  const std::size_t per_grid = static_cast<std::size_t>(6) * n * n;
  std::vector<Eigen::Vector3d> centers(grids, Eigen::Vector3d::Zero());
  if (grids > 1) {
    const auto cx = cloud.double_properties.find("center_x"), cy = cloud.double_properties.find("center_y"),
               cz = cloud.double_properties.find("center_z");
    Require(cx != cloud.double_properties.end() && cy != cloud.double_properties.end() &&
                cz != cloud.double_properties.end(),
            path.string() + ": grid_count > 1 needs center_x/center_y/center_z vertex properties");
    for (std::size_t k = 0; k < cloud.size(); ++k) {
      const int i = index_it->second[k];
      Require(i >= 0 && static_cast<std::size_t>(i) < per_grid * grids,
              path.string() + ": grid_index " + std::to_string(i) + " out of range");
      centers[i / per_grid] = Eigen::Vector3d(cx->second[k], cy->second[k], cz->second[k]);
    }
    snapshot->topology = std::make_shared<const SurfaceTopology>(MakeCubeSphereBlocks(n, grids));
  } else {
    snapshot->topology = MakeSharedCubeSphereTopology(n);
  }
  snapshot->final = true;
  const std::size_t total = snapshot->topology->size();
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  if (center) {
    c = *center;
  } else if (grids > 1) {
    c = centers[0];
  } else if (!cloud.points.empty()) {
    for (const auto& p : cloud.points) c += p;
    c /= static_cast<double>(cloud.points.size());
  }
  if (grids == 1) centers[0] = c;
  snapshot->center = c;
  if (grids > 1) snapshot->centers = centers;
  snapshot->positions.assign(total, c);
  for (std::size_t i = 0; i < total; ++i) snapshot->positions[i] = centers[i / per_grid];
  snapshot->states.assign(total, PointState::kLost);
  if (cloud.HasNormals()) snapshot->normals.assign(total, Eigen::Vector3d::Zero());
  const auto state_it = cloud.int_properties.find("state");
  for (std::size_t k = 0; k < cloud.size(); ++k) {
    const int i = index_it->second[k];
    Require(i >= 0 && static_cast<std::size_t>(i) < total,
            path.string() + ": grid_index " + std::to_string(i) + " out of range for grid_resolution " + std::to_string(n));
    snapshot->positions[i] = cloud.points[k];
    const int state = state_it != cloud.int_properties.end() ? state_it->second[k] : static_cast<int>(PointState::kFixed);
    Require(state >= static_cast<int>(PointState::kMoving) && state <= static_cast<int>(PointState::kLost),
            path.string() + ": vertex " + std::to_string(k) + ": 'state' " + std::to_string(state) + " is not a point state");
    snapshot->states[i] = static_cast<PointState>(state);
    if (cloud.HasNormals()) snapshot->normals[i] = cloud.normals[k];
  }
  if (cloud.HasNormals())
    for (std::size_t i = 0; i < total; ++i)
      if (snapshot->states[i] == PointState::kLost) snapshot->normals[i] = snapshot->topology->directions[i];
  if (grids > 1)
    snapshot->topology = std::make_shared<const SurfaceTopology>(
        StitchCubeSphereBlocks(*snapshot->topology, centers, snapshot->positions, snapshot->states));
  return snapshot;
}

}  // namespace fvg
