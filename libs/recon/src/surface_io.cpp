#include "fvg/recon/surface_io.h"

#include <algorithm>
#include <map>
#include <mutex>
#include <numeric>
#include <unordered_map>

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

namespace {

// The cells of the cube-sphere grid as a closed surface over grid indices: quads (in cyclic
// order, counter-clockwise seen from outside) and the 8 corner triangles.
struct GridCells {
  std::vector<std::array<int, 4>> quads;
  std::vector<std::array<int, 3>> triangles;
};

// Counter-clockwise seen from outside: the cyclic polygon's normal (on the unit directions)
// points away from the centre.
template <std::size_t K>
void OrientOutward(std::array<int, K>* cell, const std::vector<Eigen::Vector3d>& directions) {
  Eigen::Vector3d normal = Eigen::Vector3d::Zero(), mid = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < K; ++k) {
    normal += directions[(*cell)[k]].cross(directions[(*cell)[(k + 1) % K]]);
    mid += directions[(*cell)[k]];
  }
  if (normal.dot(mid) < 0.0) std::reverse(cell->begin(), cell->end());
}

GridCells MakeGridCells(int n) {
  const SurfaceTopology& topology = *MakeSharedCubeSphereTopology(n);
  // A cell index, or the cell across the face edge that a virtual position (row or column -1
  // or n) falls in.
  auto at = [n](int face, int row, int column) {
    if (row >= 0 && row < n && column >= 0 && column < n) return CubeSphereIndex({face, row, column}, n);
    return CubeSphereIndexFromDirection(CubeSphereDirection({face, row, column}, n), n);
  };
  GridCells cells;
  std::map<std::array<int, 4>, bool> seen_quads;
  std::map<std::array<int, 3>, bool> seen_triangles;
  auto add_quad = [&](std::array<int, 4> quad) {
    std::array<int, 4> key = quad;
    std::sort(key.begin(), key.end());
    if (std::adjacent_find(key.begin(), key.end()) != key.end()) return;  // degenerate
    if (!seen_quads.emplace(key, true).second) return;  // a seam quad, seen from the other face
    OrientOutward(&quad, topology.directions);
    cells.quads.push_back(quad);
  };
  auto add_triangle = [&](std::array<int, 3> triangle) {
    std::array<int, 3> key = triangle;
    std::sort(key.begin(), key.end());
    if (std::adjacent_find(key.begin(), key.end()) != key.end()) return;
    if (!seen_triangles.emplace(key, true).second) return;
    OrientOutward(&triangle, topology.directions);
    cells.triangles.push_back(triangle);
  };
  for (int face = 0; face < 6; ++face) {
    // Inside the face.
    for (int row = 0; row + 1 < n; ++row)
      for (int column = 0; column + 1 < n; ++column)
        add_quad({at(face, row, column), at(face, row, column + 1), at(face, row + 1, column + 1),
                  at(face, row + 1, column)});
    // Across its four edges (each seam is met from both faces; the second is dropped).
    for (int k = 0; k + 1 < n; ++k) {
      for (const int row : {-1, n}) {
        const int inner = row < 0 ? 0 : n - 1;
        add_quad({at(face, inner, k), at(face, inner, k + 1), at(face, row, k + 1), at(face, row, k)});
      }
      for (const int column : {-1, n}) {
        const int inner = column < 0 ? 0 : n - 1;
        add_quad({at(face, k, inner), at(face, k + 1, inner), at(face, k + 1, column), at(face, k, column)});
      }
    }
    // At its four corners: the corner cell and the cells across its two edges.
    for (const int row : {0, n - 1})
      for (const int column : {0, n - 1})
        add_triangle({at(face, row, column), at(face, row, column < 1 ? -1 : n), at(face, row < 1 ? -1 : n, column)});
  }
  return cells;
}

const GridCells& SharedGridCells(int n) {
  static std::mutex mutex;
  static std::map<int, std::unique_ptr<const GridCells>> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto& entry = cache[n];
  if (!entry) entry = std::make_unique<const GridCells>(MakeGridCells(n));
  return *entry;
}

// Boundary edges and their connected loops.
void CountHoles(const TriangleMesh& mesh, SurfaceMeshSummary* summary) {
  std::unordered_map<std::uint64_t, int> uses;
  uses.reserve(mesh.faces.size() * 3);
  for (const auto& f : mesh.faces)
    for (int k = 0; k < 3; ++k) {
      std::uint64_t a = static_cast<std::uint32_t>(f[k]), b = static_cast<std::uint32_t>(f[(k + 1) % 3]);
      if (a > b) std::swap(a, b);
      ++uses[(a << 32) | b];
    }
  std::vector<int> parent(mesh.vertices.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  std::vector<bool> on_boundary(mesh.vertices.size(), false);
  summary->boundary_edges = 0;
  for (const auto& [edge, count] : uses) {
    if (count != 1) continue;
    ++summary->boundary_edges;
    const int a = static_cast<int>(edge >> 32), b = static_cast<int>(edge & 0xffffffffu);
    on_boundary[a] = on_boundary[b] = true;
    parent[find(a)] = find(b);
  }
  summary->holes = 0;
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
    if (on_boundary[v] && find(static_cast<int>(v)) == static_cast<int>(v)) ++summary->holes;
}

}  // namespace

TriangleMesh SnapshotToMesh(const SurfaceSnapshot& snapshot, SurfaceMeshSummary* summary,
                            std::vector<int>* vertex_grid_index) {
  Require(snapshot.topology != nullptr && snapshot.topology->grid_resolution >= 2,
          "surface mesh: the snapshot has no cube-sphere grid topology");
  const int n = snapshot.topology->grid_resolution;
  const std::size_t per_grid = static_cast<std::size_t>(6) * n * n;
  // Several centres (recon/multi_center.h): one grid block per centre, each meshed on its own
  // grid; the blocks' patches meet at seams that are not joined, so such a mesh has boundaries.
  const std::size_t blocks = static_cast<std::size_t>(std::max(1, snapshot.topology->grid_count));
  const std::size_t total = blocks * per_grid;
  Require(snapshot.positions.size() == total && snapshot.states.size() == total,
          "surface mesh: the snapshot does not hold one position and state per grid point");
  TriangleMesh mesh;
  std::vector<int> vertex_of(total, -1);
  if (vertex_grid_index) vertex_grid_index->clear();
  for (std::size_t i = 0; i < total; ++i) {
    if (snapshot.states[i] != PointState::kFixed) continue;
    vertex_of[i] = static_cast<int>(mesh.vertices.size());
    mesh.vertices.push_back(snapshot.positions[i]);
    if (vertex_grid_index) vertex_grid_index->push_back(static_cast<int>(i));
  }
  const GridCells& cells = SharedGridCells(n);
  for (std::size_t block = 0; block < blocks; ++block) {
    const int base = static_cast<int>(block * per_grid);
    auto vertex = [&](int local) { return vertex_of[base + local]; };
    auto position = [&](int local) -> const Eigen::Vector3d& { return snapshot.positions[base + local]; };
    auto emit = [&](int a, int b, int c) { mesh.faces.push_back({vertex(a), vertex(b), vertex(c)}); };
    for (const auto& q : cells.quads) {
      int missing = -1, count = 0;
      for (int k = 0; k < 4; ++k) {
        if (vertex(q[k]) < 0) {
          missing = k;
          ++count;
        }
      }
      if (count == 0) {
        // The shorter diagonal: the split that follows the surface's fold best.
        const double ac = (position(q[0]) - position(q[2])).squaredNorm();
        const double bd = (position(q[1]) - position(q[3])).squaredNorm();
        if (ac <= bd) {
          emit(q[0], q[1], q[2]);
          emit(q[0], q[2], q[3]);
        } else {
          emit(q[0], q[1], q[3]);
          emit(q[1], q[2], q[3]);
        }
      } else if (count == 1) {
        emit(q[(missing + 1) % 4], q[(missing + 2) % 4], q[(missing + 3) % 4]);
      }
    }
    for (const auto& t : cells.triangles)
      if (vertex(t[0]) >= 0 && vertex(t[1]) >= 0 && vertex(t[2]) >= 0) emit(t[0], t[1], t[2]);
  }
  if (summary) {
    *summary = SurfaceMeshSummary();
    summary->vertices = mesh.vertices.size();
    summary->faces = mesh.faces.size();
    summary->points_not_fixed = total - mesh.vertices.size();
    CountHoles(mesh, summary);
    summary->closed = !mesh.faces.empty() && summary->boundary_edges == 0 && mesh.IsClosed();
  }
  return mesh;
}

SurfaceMeshSummary WriteSurfaceMeshPly(const std::filesystem::path& path, const SurfaceSnapshot& snapshot) {
  SurfaceMeshSummary summary;
  // Written even without faces (every point lost), so the file a script expects is there; the
  // summary says why it is empty.
  WriteMesh(path, SnapshotToMesh(snapshot, &summary));
  return summary;
}

}  // namespace fvg
