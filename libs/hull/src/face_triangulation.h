#pragma once
// Private header of libs/hull: triangulation of planar hull faces given as vertex cycles.
#include <Eigen/Core>
#include <array>
#include <vector>

namespace fvg::hull_detail {

// Triangulates the face(s) of one plane bounded by `cycles` (vertex ids into `positions`; each
// cycle keeps the face on its left seen from the side `normal` points to: outer boundaries
// counter-clockwise, holes clockwise; cycles do not cross) and appends counter-clockwise
// triangles (seen from `normal`) using only the cycles' vertices, every cycle edge exactly
// once. Geometry (orientation tests on the rounded positions, exact on those doubles) decides
// the diagonals; where the rounded positions are degenerate (coincident or collinear vertices
// of infinitesimal faces) the triangulation is still a triangulated disk / annulus with the
// given boundary (closed mesh), but may fold. Returns false in that case.
bool TriangulateFace(const std::vector<std::vector<int>>& cycles, const std::vector<Eigen::Vector3d>& positions,
                     const Eigen::Vector3d& normal, std::vector<std::array<int, 3>>* triangles);

}  // namespace fvg::hull_detail
