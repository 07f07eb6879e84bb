#pragma once
// Private header of libs/hull: the planes of the viewing-edge hull (exact_hull_edges.cpp) and
// the signs every combinatorial decision of that algorithm is made of.
//
// Every plane is n.X + h = 0 with coefficients that are exact polynomials of the input doubles
// (plane_formulas.h). A hull vertex is the intersection of three planes, V(a, b, c). The basic
// predicates are signs of determinants of plane coefficients:
//   det3(a, b, c) = n_a . (n_b x n_c)                 (the three planes meet in one point iff != 0)
//   det4(a, b, c, d) = det [n_a h_a; n_b h_b; n_c h_c; n_d h_d] = f_d(V(a, b, c)) det3(a, b, c)
// with f_d(X) = n_d.X + h_d. Each is evaluated first on intervals (CGAL::Interval_nt, tight
// coefficient intervals computed once per plane) and, only when the interval contains 0,
// exactly with CGAL::Mpzf from the input doubles.
//
// Degeneracies (four planes through one point, a vertex on a fifth plane, a line through a
// vertex) are resolved by Simulation of Simplicity: the offsets are perturbed,
// h_p + s_p eps_p with eps_0 >> eps_1 >> ... (plane ids) and s_p = PlaneSource::shrink, which
// never changes a normal. det4 is linear in the offsets, det4 = D + sum_r s_r eps_{id(r)} C_r
// with C_r the cofactor of row r's offset (a det3 of the other three normals), so an exact zero
// D takes the sign of s_r C_r for the row with the smallest plane id whose cofactor is not zero.
// Every det4 the algorithm evaluates has a non-zero cofactor (it involves a vertex or two
// crossings of a line, i.e. a non-zero det3), so the perturbed sign is never zero, and all
// decisions are those of one configuration of real planes (the input with infinitesimally
// translated planes): the combinatorics built from them are those of a real polyhedron, closed
// and manifold. The signs s_p move every plane towards its solid side (the perturbed hull lies
// inside the exact one), so where the exact hull degenerates to zero thickness (two coincident
// faces bounding it from opposite sides) the perturbed one is empty there, as the regularised
// intersection of the corefinement is.
#include <CGAL/Interval_nt.h>

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "plane_formulas.h"

namespace fvg::hull_detail {

// Interval arithmetic without its own rounding-mode switches: every function that computes with
// it holds CGAL::Protect_FPU_rounding<true> (upward rounding) itself, or is called inside one.
using IA = CGAL::Interval_nt<false>;

enum class PlaneKind : std::uint8_t { kCone, kBox, kNear, kFrustum };

// The input doubles a plane is made of (plane_formulas.h gives its coefficients in any type).
struct PlaneSource {
  PlaneKind kind = PlaneKind::kCone;
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  // cone: d_a; frustum: corner k; near: optical axis
  Eigen::Vector3d b = Eigen::Vector3d::Zero();  // cone: d_b; frustum: corner k + 1
  Eigen::Vector3d c = Eigen::Vector3d::Zero();  // cone, frustum, near: camera centre
  double value = 0.0;                           // near: depth; box: min (value) and max (value2)
  double value2 = 0.0;
  int axis = 0;                                 // box
  bool upper = false;                           // box
  // Sign of the plane's offset perturbation: the side n.X + h > 0 grows (+1) or shrinks (-1);
  // +1 for a plane whose solid side is n.X + h <= 0 (the plane moves into the solid).
  std::int8_t shrink = 1;

  template <class T>
  PlaneCoefficients<T> Coefficients() const {
    switch (kind) {
      case PlaneKind::kCone: return ConePlane<T>(a, b, c);
      case PlaneKind::kBox: return BoxPlane<T>(axis, upper, value, value2);
      case PlaneKind::kNear: return NearPlane<T>(a, c, value);
      case PlaneKind::kFrustum: return FrustumPlane<T>(a, b, c);
    }
    return {};
  }
};

struct IntervalPlane {
  std::array<IA, 3> n;
  IA h;
};

// Counters of the slow paths (per thread, summed at the end).
struct PredicateStats {
  std::uint64_t exact_det3 = 0;   // det3 signs the intervals could not decide
  std::uint64_t exact_det4 = 0;   // det4 signs the intervals could not decide
  std::uint64_t perturbed = 0;    // det4 that were exactly zero (decided by the perturbation)
  std::uint64_t exact_vertices = 0;  // vertex coordinates evaluated exactly (wide intervals)
  void Add(const PredicateStats& o) {
    exact_det3 += o.exact_det3;
    exact_det4 += o.exact_det4;
    perturbed += o.perturbed;
    exact_vertices += o.exact_vertices;
  }
};

class PlaneSet {
 public:
  int Add(const PlaneSource& source);
  int size() const { return static_cast<int>(sources_.size()); }
  const PlaneSource& source(int p) const { return sources_[p]; }
  const IntervalPlane& interval(int p) const { return intervals_[p]; }

 private:
  std::vector<PlaneSource> sources_;
  std::vector<IntervalPlane> intervals_;
};

// f_p(X) = n_p.X + h_p on intervals (inside a rounding guard).
inline IA EvalPlane(const IntervalPlane& p, const std::array<IA, 3>& x) {
  return p.n[0] * x[0] + p.n[1] * x[1] + p.n[2] * x[2] + p.h;
}
inline IA DotN(const IntervalPlane& p, const std::array<IA, 3>& u) { return p.n[0] * u[0] + p.n[1] * u[1] + p.n[2] * u[2]; }
inline std::array<IA, 3> CrossN(const IntervalPlane& a, const IntervalPlane& b) {
  return {a.n[1] * b.n[2] - a.n[2] * b.n[1], a.n[2] * b.n[0] - a.n[0] * b.n[2], a.n[0] * b.n[1] - a.n[1] * b.n[0]};
}
// Sign of an interval: -1, +1, or 0 when it contains 0 (undecided).
inline int CertainSign(const IA& x) {
  if (x.inf() > 0.0) return 1;
  if (x.sup() < 0.0) return -1;
  return 0;
}

// Exact signs (no intervals; callers filter first). The rounding mode may be anything.
// det3 of the normals of planes a, b, c in this row order.
int ExactSignDet3(const PlaneSet& planes, int a, int b, int c, PredicateStats* stats);
// det4 of rows a, b, c, d in this order, perturbed (never 0 when some cofactor is not 0; 0 only
// when all four normals are parallel to one direction). *degenerate (optional): the
// unperturbed determinant was 0.
int ExactSignDet4(const PlaneSet& planes, int a, int b, int c, int d, PredicateStats* stats, bool* degenerate = nullptr);
// Unperturbed sign of f_q(V(a, b, c)) for a plane q that is not in the set (its source given).
int ExactSideOfExtraPlane(const PlaneSet& planes, int a, int b, int c, const PlaneSource& q, PredicateStats* stats);
// Tight enclosures of the coordinates of V(a, b, c), evaluated exactly (det3(a, b, c) != 0).
std::array<IA, 3> ExactVertex(const PlaneSet& planes, int a, int b, int c, PredicateStats* stats);
// Exact sign of det(u, v, w) of three double vectors.
int ExactSignDet3(const Eigen::Vector3d& u, const Eigen::Vector3d& v, const Eigen::Vector3d& w);

// Filtered signs (intervals first, inside a rounding guard).
inline int SignDet3(const PlaneSet& planes, int a, int b, int c, PredicateStats* stats) {
  const IntervalPlane& pa = planes.interval(a);
  const IntervalPlane& pb = planes.interval(b);
  const IntervalPlane& pc = planes.interval(c);
  const int s = CertainSign(DotN(pa, CrossN(pb, pc)));
  return s != 0 ? s : ExactSignDet3(planes, a, b, c, stats);
}
int SignDet3(const Eigen::Vector3d& u, const Eigen::Vector3d& v, const Eigen::Vector3d& w);

// Vertex coordinates on intervals (Cramer's rule); exact evaluation when the intervals are wide
// (relative width above 1e-12) or the system is not certainly regular. `det3_sign`: the sign of
// det3(a, b, c) (known, non-zero).
std::array<IA, 3> VertexCoordinates(const PlaneSet& planes, int a, int b, int c, PredicateStats* stats);

}  // namespace fvg::hull_detail
