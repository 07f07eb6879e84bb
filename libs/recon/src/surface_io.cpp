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
  for (std::size_t i = 0; i < snapshot.positions.size(); ++i) {
    if (!include_unfixed && snapshot.states[i] != PointState::kFixed) continue;
    cloud.points.push_back(snapshot.positions[i]);
    if (normals) cloud.normals.push_back(snapshot.normals[i]);
    index.push_back(static_cast<int>(i));
    state.push_back(static_cast<int>(snapshot.states[i]));
    resolution.push_back(n);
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
  snapshot->topology = MakeSharedCubeSphereTopology(n);
  snapshot->final = true;
  const std::size_t total = snapshot->topology->size();
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  if (center) {
    c = *center;
  } else if (!cloud.points.empty()) {
    for (const auto& p : cloud.points) c += p;
    c /= static_cast<double>(cloud.points.size());
  }
  snapshot->center = c;
  snapshot->positions.assign(total, c);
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
  return snapshot;
}

}  // namespace fvg
