#include "fvg/hull/voxel_carving.h"

#include <array>
#include <cmath>
#include <unordered_map>

#include "fvg/core/error.h"
#include "fvg/core/progress.h"

namespace fvg {

bool VoxelCarvingOptions::Check(std::string* why) const {
  if (resolution < 4 || resolution > 1024) {
    if (why) *why = "resolution must be in [4, 1024]";
    return false;
  }
  if (refine_steps < 0 || refine_steps > 40) {
    if (why) *why = "refine_steps must be in [0, 40]";
    return false;
  }
  return true;
}

TriangleMesh MarchingTetrahedra(const std::vector<std::uint8_t>& occ, int nx, int ny, int nz,
                                const Eigen::Vector3d& origin, double spacing,
                                const std::function<Eigen::Vector3d(const Eigen::Vector3d&, const Eigen::Vector3d&)>& refine) {
  Require(occ.size() == static_cast<std::size_t>(nx) * ny * nz, "MarchingTetrahedra: grid size mismatch");
  TriangleMesh mesh;
  auto index = [&](int i, int j, int k) { return (static_cast<std::int64_t>(k) * ny + j) * nx + i; };
  auto position = [&](std::int64_t id) {
    const std::int64_t i = id % nx, j = (id / nx) % ny, k = id / (static_cast<std::int64_t>(nx) * ny);
    return Eigen::Vector3d(origin + spacing * Eigen::Vector3d(double(i), double(j), double(k)));
  };
  const std::uint64_t total = occ.size();
  std::unordered_map<std::uint64_t, int> edge_vertex;
  auto vertex_on = [&](std::int64_t in, std::int64_t out) {
    const std::uint64_t a = std::min(in, out), b = std::max(in, out);
    const std::uint64_t key = a * total + b;
    const auto it = edge_vertex.find(key);
    if (it != edge_vertex.end()) return it->second;
    const Eigen::Vector3d pa = position(in), pb = position(out);
    const Eigen::Vector3d p = refine ? refine(pa, pb) : Eigen::Vector3d(0.5 * (pa + pb));
    const int id = static_cast<int>(mesh.vertices.size());
    mesh.vertices.push_back(p);
    edge_vertex.emplace(key, id);
    return id;
  };
  static const int kTets[6][4] = {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7}, {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}};
  auto emit = [&](int a, int b, int c, const Eigen::Vector3d& in_to_out) {
    const Eigen::Vector3d& pa = mesh.vertices[a];
    const Eigen::Vector3d n = (mesh.vertices[b] - pa).cross(mesh.vertices[c] - pa);
    if (n.dot(in_to_out) >= 0.0)
      mesh.faces.push_back({a, b, c});
    else
      mesh.faces.push_back({a, c, b});
  };
  for (int k = 0; k + 1 < nz; ++k)
    for (int j = 0; j + 1 < ny; ++j)
      for (int i = 0; i + 1 < nx; ++i) {
        std::array<std::int64_t, 8> corner;
        int count = 0;
        for (int c = 0; c < 8; ++c) {
          corner[c] = index(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
          count += occ[corner[c]] != 0;
        }
        if (count == 0 || count == 8) continue;
        for (const auto& tet : kTets) {
          std::array<std::int64_t, 4> ins, outs;
          int ni = 0, no = 0;
          for (int t = 0; t < 4; ++t) {
            const std::int64_t id = corner[tet[t]];
            if (occ[id])
              ins[ni++] = id;
            else
              outs[no++] = id;
          }
          if (ni == 0 || no == 0) continue;
          Eigen::Vector3d ci = Eigen::Vector3d::Zero(), co = Eigen::Vector3d::Zero();
          for (int t = 0; t < ni; ++t) ci += position(ins[t]);
          for (int t = 0; t < no; ++t) co += position(outs[t]);
          const Eigen::Vector3d dir = co / no - ci / ni;
          if (ni == 1) {
            emit(vertex_on(ins[0], outs[0]), vertex_on(ins[0], outs[1]), vertex_on(ins[0], outs[2]), dir);
          } else if (no == 1) {
            emit(vertex_on(ins[0], outs[0]), vertex_on(ins[1], outs[0]), vertex_on(ins[2], outs[0]), dir);
          } else {
            const int q0 = vertex_on(ins[0], outs[0]), q1 = vertex_on(ins[0], outs[1]);
            const int q2 = vertex_on(ins[1], outs[1]), q3 = vertex_on(ins[1], outs[0]);
            emit(q0, q1, q2, dir);
            emit(q0, q2, q3, dir);
          }
        }
      }
  return mesh;
}

TriangleMesh CarveVoxels(const VisualHullTest& hull, const AxisBox& box, const VoxelCarvingOptions& options,
                         VoxelCarvingSummary* summary) {
  const Stopwatch watch;
  std::string why;
  Require(options.Check(&why), "voxel carving options: ", why);
  Require(box.IsValid(&why), "voxel carving box: ", why);
  VoxelCarvingSummary local;
  VoxelCarvingSummary& s = summary ? *summary : local;
  s = VoxelCarvingSummary();
  const Eigen::Vector3d size = box.Size();
  const double spacing = size.maxCoeff() / (options.resolution - 1);
  // One empty layer around the box so the surface closes.
  const int nx = static_cast<int>(std::ceil(size.x() / spacing)) + 3;
  const int ny = static_cast<int>(std::ceil(size.y() / spacing)) + 3;
  const int nz = static_cast<int>(std::ceil(size.z() / spacing)) + 3;
  const Eigen::Vector3d origin = box.min - Eigen::Vector3d::Constant(spacing);
  s.nx = nx;
  s.ny = ny;
  s.nz = nz;
  s.voxel_size = spacing;
  std::vector<std::uint8_t> occ(static_cast<std::size_t>(nx) * ny * nz, 0);
  std::vector<Eigen::Vector3d> slice;
  std::vector<std::uint8_t> inside;
  for (int k = 1; k + 1 < nz; ++k) {
    slice.clear();
    for (int j = 1; j + 1 < ny; ++j)
      for (int i = 1; i + 1 < nx; ++i) slice.push_back(origin + spacing * Eigen::Vector3d(i, j, k));
    hull.ContainsBatch(slice, &inside, &s.projections);
    std::size_t t = 0;
    for (int j = 1; j + 1 < ny; ++j)
      for (int i = 1; i + 1 < nx; ++i, ++t) {
        const std::uint8_t in = inside[t] ? 1 : 0;
        occ[(static_cast<std::size_t>(k) * ny + j) * nx + i] = in;
        s.occupied += in;
      }
  }
  s.occupied_volume = static_cast<double>(s.occupied) * spacing * spacing * spacing;
  std::function<Eigen::Vector3d(const Eigen::Vector3d&, const Eigen::Vector3d&)> refine;
  if (options.refine_steps > 0) {
    refine = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
      Eigen::Vector3d in = a, out = b;
      for (int r = 0; r < options.refine_steps; ++r) {
        const Eigen::Vector3d mid = 0.5 * (in + out);
        if (hull.Contains(mid, &s.projections))
          in = mid;
        else
          out = mid;
      }
      return Eigen::Vector3d(0.5 * (in + out));
    };
  }
  TriangleMesh mesh = MarchingTetrahedra(occ, nx, ny, nz, origin, spacing, refine);
  s.num_vertices = mesh.vertices.size();
  s.num_faces = mesh.faces.size();
  s.closed = mesh.IsClosed();
  s.mesh_volume = mesh.empty() ? 0.0 : mesh.SignedVolume();
  s.time_ms = watch.ElapsedMs();
  if (mesh.empty())
    s.message = "no grid point lies inside the visual hull: empty result";
  else
    s.message = "carved " + std::to_string(s.occupied) + " of " + std::to_string(occ.size()) + " grid points";
  return mesh;
}

}  // namespace fvg
