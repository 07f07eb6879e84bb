#include "fvg/hull/voxel_carving.h"

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <unordered_map>

#include "fvg/core/error.h"
#include "fvg/core/progress.h"

namespace fvg {
namespace {

// Runs body(begin, end) over [0, n) on `num_threads` threads (0 = all; 1 = this thread).
template <class Body>
void ParallelRange(std::size_t n, int num_threads, std::size_t grain, const Body& body) {
  if (num_threads == 1 || n <= grain) {
    body(std::size_t{0}, n);
    return;
  }
  std::unique_ptr<tbb::global_control> control;
  if (num_threads > 0) control = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, num_threads);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain),
                    [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); });
}

}  // namespace

bool VoxelCarvingOptions::Check(std::string* why) const {
  if (resolution < 4 || resolution > 1024) {
    if (why) *why = "resolution must be in [4, 1024]";
    return false;
  }
  if (refine_steps < 0 || refine_steps > 40) {
    if (why) *why = "refine_steps must be in [0, 40]";
    return false;
  }
  if (num_threads < 0) {
    if (why) *why = "num_threads must be >= 0";
    return false;
  }
  return true;
}

TriangleMesh MarchingTetrahedra(const std::vector<std::uint8_t>& occ, int nx, int ny, int nz,
                                const Eigen::Vector3d& origin, double spacing,
                                const std::function<Eigen::Vector3d(const Eigen::Vector3d&, const Eigen::Vector3d&)>& refine,
                                int num_threads, Progress* progress) {
  Require(occ.size() == static_cast<std::size_t>(nx) * ny * nz, "MarchingTetrahedra: grid size mismatch");
  TriangleMesh mesh;
  auto index = [&](int i, int j, int k) { return (static_cast<std::int64_t>(k) * ny + j) * nx + i; };
  auto position = [&](std::int64_t id) {
    const std::int64_t i = id % nx, j = (id / nx) % ny, k = id / (static_cast<std::int64_t>(nx) * ny);
    return Eigen::Vector3d(origin + spacing * Eigen::Vector3d(double(i), double(j), double(k)));
  };
  const std::uint64_t total = occ.size();
  // Pass 1: the topology, with one vertex per crossed grid edge (its ends recorded); the
  // positions come after, in parallel.
  std::unordered_map<std::uint64_t, int> edge_vertex;
  std::vector<std::array<std::int64_t, 2>> ends;  // per vertex: inside and outside grid point
  auto vertex_on = [&](std::int64_t in, std::int64_t out) {
    const std::uint64_t a = std::min(in, out), b = std::max(in, out);
    const std::uint64_t key = a * total + b;
    const auto it = edge_vertex.find(key);
    if (it != edge_vertex.end()) return it->second;
    const int id = static_cast<int>(ends.size());
    ends.push_back({in, out});
    edge_vertex.emplace(key, id);
    return id;
  };
  struct Triangle {
    std::array<int, 3> v;
    Eigen::Vector3d in_to_out;
  };
  std::vector<Triangle> triangles;
  static const int kTets[6][4] = {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7}, {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}};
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
            triangles.push_back({{vertex_on(ins[0], outs[0]), vertex_on(ins[0], outs[1]), vertex_on(ins[0], outs[2])}, dir});
          } else if (no == 1) {
            triangles.push_back({{vertex_on(ins[0], outs[0]), vertex_on(ins[1], outs[0]), vertex_on(ins[2], outs[0])}, dir});
          } else {
            const int q0 = vertex_on(ins[0], outs[0]), q1 = vertex_on(ins[0], outs[1]);
            const int q2 = vertex_on(ins[1], outs[1]), q3 = vertex_on(ins[1], outs[0]);
            triangles.push_back({{q0, q1, q2}, dir});
            triangles.push_back({{q0, q2, q3}, dir});
          }
        }
      }
  // Pass 2: the vertices on their edges.
  mesh.vertices.resize(ends.size());
  if (progress != nullptr) progress->SetTotal(ends.size());
  ParallelRange(ends.size(), refine ? num_threads : 1, 256, [&](std::size_t begin, std::size_t end) {
    for (std::size_t v = begin; v < end; ++v) {
      const Eigen::Vector3d pa = position(ends[v][0]), pb = position(ends[v][1]);
      mesh.vertices[v] = refine ? refine(pa, pb) : Eigen::Vector3d(0.5 * (pa + pb));
    }
    if (progress != nullptr) progress->Add(end - begin);
  });
  // Pass 3: triangles oriented from inside to outside, decided on the edge midpoints (where
  // marching tetrahedra's triangles are never degenerate, so the orientation is consistent
  // whatever the bisection did to the positions).
  mesh.faces.reserve(triangles.size());
  auto midpoint = [&](int v) { return Eigen::Vector3d(0.5 * (position(ends[v][0]) + position(ends[v][1]))); };
  for (const Triangle& t : triangles) {
    const Eigen::Vector3d pa = midpoint(t.v[0]);
    const Eigen::Vector3d n = (midpoint(t.v[1]) - pa).cross(midpoint(t.v[2]) - pa);
    if (n.dot(t.in_to_out) >= 0.0)
      mesh.faces.push_back(t.v);
    else
      mesh.faces.push_back({t.v[0], t.v[2], t.v[1]});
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
  tbb::combinable<std::uint64_t> projections([] { return std::uint64_t{0}; });
  tbb::combinable<std::uint64_t> occupied([] { return std::uint64_t{0}; });
  Progress grid_progress("voxel carving: grid", static_cast<std::size_t>(nz - 2), options.progress, "slabs");
  grid_progress.SetFirstLineAfter(1.0);
  ParallelRange(static_cast<std::size_t>(nz - 2), options.num_threads, 1, [&](std::size_t begin, std::size_t end) {
    std::uint64_t& p = projections.local();
    std::uint64_t& o = occupied.local();
    for (std::size_t kk = begin; kk < end; ++kk) {
      const int k = static_cast<int>(kk) + 1;
      for (int j = 1; j + 1 < ny; ++j)
        for (int i = 1; i + 1 < nx; ++i) {
          const std::uint8_t in = hull.Contains(origin + spacing * Eigen::Vector3d(i, j, k), &p) ? 1 : 0;
          occ[(static_cast<std::size_t>(k) * ny + j) * nx + i] = in;
          o += in;
        }
      grid_progress.Add();
    }
  });
  grid_progress.Done();
  s.occupied = occupied.combine(std::plus<std::uint64_t>());
  s.occupied_volume = static_cast<double>(s.occupied) * spacing * spacing * spacing;
  std::function<Eigen::Vector3d(const Eigen::Vector3d&, const Eigen::Vector3d&)> refine;
  if (options.refine_steps > 0) {
    refine = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
      std::uint64_t& p = projections.local();
      Eigen::Vector3d in = a, out = b;
      for (int r = 0; r < options.refine_steps; ++r) {
        const Eigen::Vector3d mid = 0.5 * (in + out);
        if (hull.Contains(mid, &p))
          in = mid;
        else
          out = mid;
      }
      return Eigen::Vector3d(0.5 * (in + out));
    };
  }
  Progress surface_progress("voxel carving: surface", 0, options.progress, "vertices");
  surface_progress.SetFirstLineAfter(1.0);
  TriangleMesh mesh = MarchingTetrahedra(occ, nx, ny, nz, origin, spacing, refine, options.num_threads, &surface_progress);
  surface_progress.Done();
  s.projections = projections.combine(std::plus<std::uint64_t>());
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
