#pragma once
// Vertex-set comparison of two meshes for hull tests (brute force over a sorted list, no code
// under test).
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <vector>

#include "fvg/io/mesh_io.h"

namespace fvg::testing {

// The vertices of `x` without a vertex of `y` within `tol`.
inline std::size_t VerticesWithoutMatch(const TriangleMesh& x, const TriangleMesh& y, double tol) {
  std::vector<std::array<double, 3>> ys;
  for (const Eigen::Vector3d& p : y.vertices) ys.push_back({p.x(), p.y(), p.z()});
  std::sort(ys.begin(), ys.end());
  std::size_t unmatched = 0;
  for (const Eigen::Vector3d& p : x.vertices) {
    auto it = std::lower_bound(ys.begin(), ys.end(), std::array<double, 3>{p.x() - tol, -1e300, -1e300});
    bool found = false;
    for (; it != ys.end() && (*it)[0] <= p.x() + tol && !found; ++it)
      found = (Eigen::Vector3d((*it)[0], (*it)[1], (*it)[2]) - p).norm() <= tol;
    if (!found) ++unmatched;
  }
  return unmatched;
}

// Both ways: 0 when every vertex of either mesh has one of the other within `tol`.
inline std::size_t UnmatchedVertices(const TriangleMesh& a, const TriangleMesh& b, double tol) {
  return VerticesWithoutMatch(a, b, tol) + VerticesWithoutMatch(b, a, tol);
}

}  // namespace fvg::testing
