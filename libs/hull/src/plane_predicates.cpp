// Exact evaluation of the plane predicates (see plane_predicates.h). CGAL::Mpzf: exact ring
// arithmetic on doubles (no division, no gcd); every coefficient is a polynomial of the input
// doubles, so every determinant is exact in it.
#include "plane_predicates.h"

#include <CGAL/Mpzf.h>

#include <algorithm>
#include <cmath>

namespace fvg::hull_detail {
namespace {

using Zf = CGAL::Mpzf;
using ZPlane = PlaneCoefficients<Zf>;

int ToInt(CGAL::Sign s) { return s == CGAL::POSITIVE ? 1 : (s == CGAL::NEGATIVE ? -1 : 0); }

Zf Det3(const Vec3<Zf>& a, const Vec3<Zf>& b, const Vec3<Zf>& c) { return Dot(a, Cross(b, c)); }

}  // namespace

int PlaneSet::Add(const PlaneSource& source) {
  CGAL::Protect_FPU_rounding<true> guard;
  const PlaneCoefficients<IA> p = source.Coefficients<IA>();
  sources_.push_back(source);
  intervals_.push_back({p.n, p.h});
  return static_cast<int>(sources_.size()) - 1;
}

int ExactSignDet3(const PlaneSet& planes, int a, int b, int c, PredicateStats* stats) {
  if (stats) ++stats->exact_det3;
  const ZPlane pa = planes.source(a).Coefficients<Zf>();
  const ZPlane pb = planes.source(b).Coefficients<Zf>();
  const ZPlane pc = planes.source(c).Coefficients<Zf>();
  return ToInt(Det3(pa.n, pb.n, pc.n).sign());
}

int ExactSignDet4(const PlaneSet& planes, int a, int b, int c, int d, PredicateStats* stats, bool* degenerate) {
  if (stats) ++stats->exact_det4;
  const std::array<int, 4> ids{a, b, c, d};
  std::array<ZPlane, 4> p;
  for (int r = 0; r < 4; ++r) p[r] = planes.source(ids[r]).Coefficients<Zf>();
  // Expansion along the offset column: det4 = sum_r h_r C_r, C_r = (-1)^(r+1) det3(other rows)
  // (rows 0-based); the cofactors are also the perturbation's coefficients.
  std::array<Zf, 4> cof;
  for (int r = 0; r < 4; ++r) {
    std::array<const Vec3<Zf>*, 3> rest;
    int k = 0;
    for (int q = 0; q < 4; ++q)
      if (q != r) rest[k++] = &p[q].n;
    cof[r] = Det3(*rest[0], *rest[1], *rest[2]);
    if (r % 2 == 0) cof[r] = -cof[r];
  }
  Zf det = p[0].h * cof[0];
  for (int r = 1; r < 4; ++r) det = det + p[r].h * cof[r];
  const int s = ToInt(det.sign());
  if (degenerate) *degenerate = s == 0;
  if (s != 0) return s;
  if (stats) ++stats->perturbed;
  // Simulation of Simplicity: eps of the smallest plane id dominates.
  std::array<int, 4> order{0, 1, 2, 3};
  std::sort(order.begin(), order.end(), [&](int x, int y) { return ids[x] < ids[y]; });
  for (int r : order) {
    const int cs = ToInt(cof[r].sign());
    if (cs != 0) return cs * planes.source(ids[r]).shrink;
  }
  return 0;
}

int ExactSideOfExtraPlane(const PlaneSet& planes, int a, int b, int c, const PlaneSource& q, PredicateStats* stats) {
  if (stats) ++stats->exact_det4;
  const ZPlane pa = planes.source(a).Coefficients<Zf>();
  const ZPlane pb = planes.source(b).Coefficients<Zf>();
  const ZPlane pc = planes.source(c).Coefficients<Zf>();
  const ZPlane pq = q.Coefficients<Zf>();
  // f_q(V) = det4(a, b, c, q) / det3(a, b, c).
  const Zf d3 = Det3(pa.n, pb.n, pc.n);
  const Zf d4 = -pa.h * Det3(pb.n, pc.n, pq.n) + pb.h * Det3(pa.n, pc.n, pq.n) - pc.h * Det3(pa.n, pb.n, pq.n) +
                pq.h * d3;
  return ToInt(d4.sign()) * ToInt(d3.sign());
}

std::array<IA, 3> ExactVertex(const PlaneSet& planes, int a, int b, int c, PredicateStats* stats) {
  if (stats) ++stats->exact_vertices;
  const ZPlane pa = planes.source(a).Coefficients<Zf>();
  const ZPlane pb = planes.source(b).Coefficients<Zf>();
  const ZPlane pc = planes.source(c).Coefficients<Zf>();
  // N X = -h (rows a, b, c): X_k = det(N with column k replaced by -h) / det(N).
  const Zf den = Det3(pa.n, pb.n, pc.n);
  const std::pair<double, double> di = den.to_interval();
  std::array<IA, 3> x;
  CGAL::Protect_FPU_rounding<true> guard;
  const IA iden(di.first, di.second);
  for (int k = 0; k < 3; ++k) {
    Vec3<Zf> ra = pa.n, rb = pb.n, rc = pc.n;
    ra[k] = -pa.h;
    rb[k] = -pb.h;
    rc[k] = -pc.h;
    const std::pair<double, double> ni = Det3(ra, rb, rc).to_interval();
    x[k] = IA(ni.first, ni.second) / iden;
  }
  return x;
}

int ExactSignDet3(const Eigen::Vector3d& u, const Eigen::Vector3d& v, const Eigen::Vector3d& w) {
  return ToInt(Det3(ToVec3<Zf>(u), ToVec3<Zf>(v), ToVec3<Zf>(w)).sign());
}

int SignDet3(const Eigen::Vector3d& u, const Eigen::Vector3d& v, const Eigen::Vector3d& w) {
  {
    CGAL::Protect_FPU_rounding<true> guard;
    const Vec3<IA> a = ToVec3<IA>(u), b = ToVec3<IA>(v), c = ToVec3<IA>(w);
    const int s = CertainSign(Dot(a, Cross(b, c)));
    if (s != 0) return s;
  }
  return ExactSignDet3(u, v, w);
}

std::array<IA, 3> VertexCoordinates(const PlaneSet& planes, int a, int b, int c, PredicateStats* stats) {
  {
    CGAL::Protect_FPU_rounding<true> guard;
    const IntervalPlane& pa = planes.interval(a);
    const IntervalPlane& pb = planes.interval(b);
    const IntervalPlane& pc = planes.interval(c);
    const IA den = DotN(pa, CrossN(pb, pc));
    if (CertainSign(den) != 0) {
      std::array<IA, 3> x;
      bool tight = true;
      for (int k = 0; k < 3 && tight; ++k) {
        std::array<IA, 3> ra = pa.n, rb = pb.n, rc = pc.n;
        ra[k] = -pa.h;
        rb[k] = -pb.h;
        rc[k] = -pc.h;
        const IA num = ra[0] * (rb[1] * rc[2] - rb[2] * rc[1]) - ra[1] * (rb[0] * rc[2] - rb[2] * rc[0]) +
                       ra[2] * (rb[0] * rc[1] - rb[1] * rc[0]);
        x[k] = num / den;
        const double width = x[k].sup() - x[k].inf();
        tight = std::isfinite(width) && width <= 1e-10 * std::max(1.0, std::max(std::abs(x[k].inf()), std::abs(x[k].sup())));
      }
      if (tight) return x;
    }
  }
  return ExactVertex(planes, a, b, c, stats);
}

}  // namespace fvg::hull_detail
