#include "fvg/recon/sphere_grid.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>

#include "fvg/core/error.h"

namespace fvg {
namespace {

constexpr double kQuarterPi = 0.78539816339744831;

struct FaceFrame {
  Eigen::Vector3d normal, column_axis, row_axis;  // column x row = normal
};

const FaceFrame& Face(int f) {
  static const FaceFrame faces[6] = {
      {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}},   {{-1, 0, 0}, {0, 0, 1}, {0, 1, 0}},
      {{0, 1, 0}, {0, 0, 1}, {1, 0, 0}},   {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}},
      {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}},   {{0, 0, -1}, {0, 1, 0}, {1, 0, 0}},
  };
  return faces[f];
}

// Equiangular coordinate of cell centre k (may be outside 0..N-1 for virtual neighbours).
double CellAngle(int k, int n) { return (-1.0 + (2.0 * k + 1.0) / n) * kQuarterPi; }

Eigen::Vector3d DirectionOf(int face, int column, int row, int n) {
  const FaceFrame& f = Face(face);
  return (f.normal + std::tan(CellAngle(column, n)) * f.column_axis + std::tan(CellAngle(row, n)) * f.row_axis)
      .normalized();
}

int CellOfAngle(double angle, int n) {
  const int k = static_cast<int>(std::floor((angle / kQuarterPi + 1.0) * 0.5 * n));
  return std::clamp(k, 0, n - 1);
}

}  // namespace

int CubeSphereResolutionForCount(int ns) {
  Require(ns > 0, "sphere grid: ns must be positive (got " + std::to_string(ns) + ")");
  return std::max(2, static_cast<int>(std::lround(std::sqrt(ns / 6.0))));
}

CubeSphereCell CubeSphereCellFromIndex(int index, int n) {
  CubeSphereCell c;
  c.face = index / (n * n);
  const int rest = index % (n * n);
  c.row = rest / n;
  c.column = rest % n;
  return c;
}

int CubeSphereIndex(const CubeSphereCell& cell, int n) { return cell.face * n * n + cell.row * n + cell.column; }

Eigen::Vector3d CubeSphereDirection(const CubeSphereCell& cell, int n) {
  return DirectionOf(cell.face, cell.column, cell.row, n);
}

int CubeSphereIndexFromDirection(const Eigen::Vector3d& d, int n) {
  int axis = 0;
  d.cwiseAbs().maxCoeff(&axis);
  const int face = 2 * axis + (d[axis] < 0 ? 1 : 0);
  const FaceFrame& f = Face(face);
  const double dn = d.dot(f.normal);
  const int column = CellOfAngle(std::atan(d.dot(f.column_axis) / dn), n);
  const int row = CellOfAngle(std::atan(d.dot(f.row_axis) / dn), n);
  return CubeSphereIndex({face, row, column}, n);
}

SurfaceTopology MakeCubeSphereTopology(int n) {
  Require(n >= 2 && n <= 4096, "sphere grid: grid_resolution must be in [2, 4096] (got " + std::to_string(n) + ")");
  SurfaceTopology t;
  t.grid_resolution = n;
  const int total = 6 * n * n;
  t.directions.resize(total);
  t.neighbors.resize(total);
  // Counter-clockwise around the point seen from outside (column axis x row axis = outward).
  static const int ring[8][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}};
  for (int face = 0; face < 6; ++face) {
    for (int row = 0; row < n; ++row) {
      for (int column = 0; column < n; ++column) {
        const int index = CubeSphereIndex({face, row, column}, n);
        t.directions[index] = DirectionOf(face, column, row, n);
        std::array<int, 8> nb;
        nb.fill(-1);
        int count = 0;
        for (const auto& step : ring) {
          const int c = column + step[0];
          const int r = row + step[1];
          int j;
          if (c >= 0 && c < n && r >= 0 && r < n) {
            j = CubeSphereIndex({face, r, c}, n);
          } else {
            // Virtual cell beyond the face edge: its direction lands in the neighbouring face.
            // Beyond a cube corner the diagonal cell does not exist (three faces meet): its
            // direction maps onto a cell already in the ring and is dropped as a duplicate.
            j = CubeSphereIndexFromDirection(DirectionOf(face, c, r, n), n);
          }
          if (j == index || std::find(nb.begin(), nb.begin() + count, j) != nb.begin() + count) continue;
          nb[count++] = j;
        }
        t.neighbors[index] = nb;
      }
    }
  }
  return t;
}

std::shared_ptr<const SurfaceTopology> MakeSharedCubeSphereTopology(int n) {
  // Immutable and fully determined by N: built once per N and shared (thread-safe).
  static std::mutex mutex;
  static std::map<int, std::shared_ptr<const SurfaceTopology>> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto& entry = cache[n];
  if (!entry) entry = std::make_shared<const SurfaceTopology>(MakeCubeSphereTopology(n));
  return entry;
}

Eigen::Vector3d GridNormal(const SurfaceTopology& topology, const std::vector<Eigen::Vector3d>& positions,
                           int index, const std::vector<bool>& usable, const Eigen::Vector3d& fallback) {
  const Eigen::Vector3d& p = positions[index];
  int ring[8];
  int count = 0;
  for (int j : topology.neighbors[index]) {
    if (j < 0) continue;
    ring[count++] = j;
  }
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int pairs = 0;
  for (int k = 0; k < count; ++k) {
    const int a = ring[k];
    const int b = ring[(k + 1) % count];
    if (!usable.empty() && (!usable[a] || !usable[b])) continue;
    sum += (positions[a] - p).cross(positions[b] - p);
    ++pairs;
  }
  const Eigen::Vector3d& radial = topology.directions[index];
  if (pairs < 2 || !(sum.norm() > 0.0) || !std::isfinite(sum.norm())) return fallback;
  Eigen::Vector3d normal = sum.normalized();
  if (normal.dot(radial) < 0.0) normal = -normal;
  return normal;
}

SurfaceTopology MakeCubeSphereBlocks(int n, int grid_count) {
  Require(grid_count >= 1 && grid_count <= 64, "cube-sphere blocks: grid_count must be in 1..64");
  const std::shared_ptr<const SurfaceTopology> one = MakeSharedCubeSphereTopology(n);
  SurfaceTopology t;
  t.grid_resolution = n;
  t.grid_count = grid_count;
  const int m = static_cast<int>(one->size());
  t.directions.reserve(static_cast<std::size_t>(m) * grid_count);
  t.neighbors.reserve(static_cast<std::size_t>(m) * grid_count);
  for (int b = 0; b < grid_count; ++b)
    for (int i = 0; i < m; ++i) {
      t.directions.push_back(one->directions[i]);
      std::array<int, 8> ring = one->neighbors[i];
      for (int& j : ring)
        if (j >= 0) j += b * m;
      t.neighbors.push_back(ring);
    }
  return t;
}

SurfaceTopology StitchCubeSphereBlocks(const SurfaceTopology& blocks, const std::vector<Eigen::Vector3d>& centers,
                                       const std::vector<Eigen::Vector3d>& positions,
                                       const std::vector<PointState>& states, double reach) {
  const int n = blocks.grid_resolution;
  const int count = blocks.grid_count;
  const std::size_t m = static_cast<std::size_t>(6) * n * n;
  Require(n >= 2 && count >= 1 && blocks.size() == m * count, "stitching: not a cube-sphere block topology");
  Require(centers.size() == static_cast<std::size_t>(count) && positions.size() == blocks.size() &&
              states.size() == blocks.size(),
          "stitching: centres, positions or states do not match the topology");
  SurfaceTopology out = blocks;
  if (count == 1) return out;
  const double angular_spacing = 0.5 * M_PI / n;
  auto fixed = [&](int i) { return i >= 0 && states[i] == PointState::kFixed; };
  for (std::size_t a = 0; a < blocks.size(); ++a) {
    if (!fixed(static_cast<int>(a))) continue;
    const int block = static_cast<int>(a / m);
    std::array<int, 8>& ring = out.neighbors[a];
    const double radius = reach * angular_spacing * (positions[a] - centers[block]).norm();
    for (int& entry : ring) {
      if (entry < 0 || fixed(entry)) continue;
      int best = -1;
      double best_distance = radius;
      for (int other = 0; other < count; ++other) {
        if (other == block) continue;
        const Eigen::Vector3d d = positions[a] - centers[other];
        if (!(d.norm() > 0)) continue;
        const int j = CubeSphereIndexFromDirection(d.normalized(), n);
        const int base = other * static_cast<int>(m);
        auto consider = [&](int candidate) {
          if (!fixed(candidate)) return;
          if (std::find(ring.begin(), ring.end(), candidate) != ring.end()) return;
          const double distance = (positions[candidate] - positions[a]).norm();
          if (distance < best_distance) {
            best_distance = distance;
            best = candidate;
          }
        };
        consider(base + j);
        for (int k : blocks.neighbors[base + j]) {
          if (k < 0) continue;
          consider(k);
          for (int l : blocks.neighbors[k])
            if (l >= 0) consider(l);
        }
      }
      if (best >= 0) entry = best;
    }
  }
  return out;
}

}  // namespace fvg
