// Exact visual hull, per-face algorithm: the exact 2D geometry in a face's plane (see
// faces_exact_points.h). Every exact number here evaluates from the input doubles.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "faces_exact_points.h"

namespace fvg::hull_detail::faces {

// Double approximation without forcing exact evaluation (CGAL::to_double may compute exactly).
// The interval's midpoint when it is tight; otherwise the exact value (cheap for the direct
// exact points; their intervals, from the lazy lines' intervals, can be wide where two lines are
// nearly parallel, and the double-precision culling, hull-plane skipping, seeds and the outer
// rectangle below rely on these approximations). `abs_tol`: a width that is tight enough in
// absolute terms (coordinates near 0, where the relative test fails and the exact evaluation of
// a seed's or a corner's DAG cost ~6 % of the time; ProcessFace passes 1e-11 x the box's scale,
// far below the 1e-9 margins of those double-precision steps).
double Approx(const FT& x, double abs_tol) {
  const std::pair<double, double> i = CGAL::to_interval(x);
  const double width = i.second - i.first;
  if (width <= std::max(1e-11 * std::max(std::abs(i.first), std::abs(i.second)), abs_tol))
    return 0.5 * (i.first + i.second);
  return CGAL::to_double(x.exact());
}

ExactPlane MakeExactPlane(const Problem& pb, int id) { return PlaneOf<FT>(pb, id); }


Chart MakeChart(const ExactPlane& plane, const Problem* pb, int plane_id) {
  Chart c;
  c.plane = plane;
  c.pb = pb;
  c.plane_id = plane_id;
  for (int k = 0; k < 3; ++k) c.n_dbl[k] = Approx(plane.n[k]);
  c.h_dbl = Approx(plane.h);
  c.n_dbl.cwiseAbs().maxCoeff(&c.drop);
  c.a0 = (c.drop + 1) % 3;
  c.a1 = (c.drop + 2) % 3;
  c.sign = CGAL::sign(plane.n[c.drop]) == CGAL::NEGATIVE ? -1 : 1;
  if (c.sign < 0) std::swap(c.a0, c.a1);
  return c;
}

// The exact point of the chart's plane above (x, y), rounded to doubles. The same exact point
// reached by different constructions (on different faces) rounds to the same doubles, so these
// coordinates identify hull vertices across faces (forces exact evaluation: output vertices only).
Eigen::Vector3d LiftExact(const Chart& c, const Point2& p) {
  if (c.direct()) {
    // The same rational as below, from the point's exact value and the plane's coefficients
    // (no lazy nodes: each would cost an exact evaluation of its own).
    if (c.plane_q.empty()) {
      const Problem::ZPlane& z = c.pb->zplanes[c.plane_id];
      c.plane_q = {EQ(z.n[0]), EQ(z.n[1]), EQ(z.n[2]), EQ(z.h)};
    }
    const EK::Point_2& e = CGAL::exact(p);
    const auto& q = c.plane_q;
    const EQ z = -(q[c.a0] * e.x() + q[c.a1] * e.y() + q[3]) / q[c.drop];
    Eigen::Vector3d X;
    X[c.a0] = CGAL::to_double(e.x());
    X[c.a1] = CGAL::to_double(e.y());
    X[c.drop] = CGAL::to_double(z);
    return X;
  }
  const auto& n = c.plane.n;
  const FT z = -(n[c.a0] * p.x() + n[c.a1] * p.y() + c.plane.h) / n[c.drop];
  Eigen::Vector3d X;
  X[c.a0] = CGAL::to_double(p.x().exact());
  X[c.a1] = CGAL::to_double(p.y().exact());
  X[c.drop] = CGAL::to_double(z.exact());
  return X;
}

// The exact intersection of the chart's plane with two other planes (ids into
// Problem::zplanes), rounded like LiftExact: the same rational point, so the same doubles. Used
// for arrangement vertices, whose own exact evaluation (a crossing of two segments, in mpq) is
// the expensive part. Tries pairs of `planes` until two are independent of the chart's plane;
// false when none are (then LiftExact).
// `chart_point` (optional): the same exact point in the chart, for the triangulation.
bool LiftByPlanes(const Chart& c, const std::vector<int>& planes, Eigen::Vector3d* X, EK::Point_2* chart_point) {
  const Problem::ZPlane& f = c.pb->zplanes[c.plane_id];
  auto det3 = [](const std::array<const Zf*, 3>& r0, const std::array<const Zf*, 3>& r1, const std::array<const Zf*, 3>& r2) {
    return *r0[0] * (*r1[1] * *r2[2] - *r1[2] * *r2[1]) - *r0[1] * (*r1[0] * *r2[2] - *r1[2] * *r2[0]) +
           *r0[2] * (*r1[0] * *r2[1] - *r1[1] * *r2[0]);
  };
  for (std::size_t i = 0; i < planes.size(); ++i) {
    for (std::size_t j = i + 1; j < planes.size(); ++j) {
      const Problem::ZPlane& p = c.pb->zplanes[planes[i]];
      const Problem::ZPlane& q = c.pb->zplanes[planes[j]];
      const std::array<const Zf*, 3> rf{&f.n[0], &f.n[1], &f.n[2]}, rp{&p.n[0], &p.n[1], &p.n[2]}, rq{&q.n[0], &q.n[1], &q.n[2]};
      const Zf det = det3(rf, rp, rq);
      if (det.is_zero()) continue;
      // n.X = -h0 for the three planes (Cramer's rule).
      const Zf hf = -f.h, hp = -p.h, hq = -q.h;
      const EQ qdet(det);
      std::array<EQ, 3> exact;
      for (int k = 0; k < 3; ++k) {
        std::array<const Zf*, 3> af = rf, ap = rp, aq = rq;
        af[k] = &hf;
        ap[k] = &hp;
        aq[k] = &hq;
        exact[k] = EQ(det3(af, ap, aq)) / qdet;
        (*X)[k] = CGAL::to_double(exact[k]);
      }
      if (chart_point) *chart_point = EK::Point_2(exact[c.a0], exact[c.a1]);
      return true;
    }
  }
  return false;
}

Eigen::Vector3d Lift(const Chart& c, double x, double y) {
  Eigen::Vector3d X;
  X[c.a0] = x;
  X[c.a1] = y;
  X[c.drop] = -(c.n_dbl[c.a0] * x + c.n_dbl[c.a1] * y + c.h_dbl) / c.n_dbl[c.drop];
  return X;
}



// A chart line with double coefficients (exactly representable).
Line2 DoubleLine(double a, double b, double c, int label) {
  Line2 l{FT(a), FT(b), FT(c), label, LineSpec{}};
  l.spec.dbl = {a, b, c};
  return l;
}

// Restriction of the 3D affine function m.X + m0 to the chart, scaled by |n[drop]| > 0.
// `zplane`: the same plane's entry in Problem::zplanes.
Line2 Restrict(const Chart& ch, const std::array<FT, 3>& m, const FT& m0, int label, int zplane) {
  const auto& n = ch.plane.n;
  const int dr = ch.drop;
  Line2 l;
  l.a = m[ch.a0] * n[dr] - m[dr] * n[ch.a0];
  l.b = m[ch.a1] * n[dr] - m[dr] * n[ch.a1];
  l.c = m0 * n[dr] - m[dr] * ch.plane.h;
  if (ch.sign < 0) {
    l.a = -l.a;
    l.b = -l.b;
    l.c = -l.c;
  }
  l.label = label;
  l.spec.zplane = zplane;
  return l;
}

Line2 Negated(Line2 l) {
  l.a = -l.a;
  l.b = -l.b;
  l.c = -l.c;
  return l;
}


Point2 Intersect(const Line2& p, const Line2& q) {
  const FT det = p.a * q.b - q.a * p.b;
  return Point2((p.b * q.c - q.b * p.c) / det, (p.c * q.a - q.c * p.a) / det);
}

namespace {

// ---------------------------------------------------------------------------------------------
// Exact points. The sweep of CGAL's arrangement compares equal points exactly (consecutive
// segments of a chain share their endpoint on a ray), and every lazy node of a construction
// DAG evaluated exactly costs an mpq operation with gcd and a std::call_once (a futex syscall
// in glibc). The points the arrangement starts from are therefore lazy points with the usual
// interval approximation but a flat exact evaluation: from the input doubles with Mpzf (exact
// ring arithmetic) and one rational division per coordinate. Their exact values are the same
// rationals as the DAGs', so rounding and vertex identification are unchanged (build with
// -DFVG_HULL_CHECK_RECIPES to compare every direct point with its lazy DAG).
struct PointRecipe {
  const Problem* pb = nullptr;
  int face_zplane = -1;
  int drop = 2, a0 = 0, a1 = 1;
  bool ray = false;      // true: the ray center + t * direction meets the face plane
  LineSpec l1, l2;       // false: the two chart lines meet
  Eigen::Vector3d center, direction;

  std::array<Zf, 3> ZLine(const LineSpec& s) const {
    if (s.zplane < 0) return {Zf(s.dbl[0]), Zf(s.dbl[1]), Zf(s.dbl[2])};
    const Problem::ZPlane& f = pb->zplanes[face_zplane];
    const Problem::ZPlane& m = pb->zplanes[s.zplane];
    const Zf& nd = f.n[drop];
    return {m.n[a0] * nd - m.n[drop] * f.n[a0], m.n[a1] * nd - m.n[drop] * f.n[a1], m.h * nd - m.n[drop] * f.h};
  }

  EK::Point_2 Compute() const {
    if (ray) {
      const Problem::ZPlane& f = pb->zplanes[face_zplane];
      const Zf cx(center.x()), cy(center.y()), cz(center.z());
      const Zf num = -(f.n[0] * cx + f.n[1] * cy + f.n[2] * cz + f.h);
      const Zf den = f.n[0] * Zf(direction.x()) + f.n[1] * Zf(direction.y()) + f.n[2] * Zf(direction.z());
      const EQ qden(den);
      const EQ x(EQ(Zf(center[a0]) * den + Zf(direction[a0]) * num) / qden);
      const EQ y(EQ(Zf(center[a1]) * den + Zf(direction[a1]) * num) / qden);
      return EK::Point_2(x, y);
    }
    const std::array<Zf, 3> p = ZLine(l1), q = ZLine(l2);
    const Zf det = p[0] * q[1] - q[0] * p[1];
    const EQ qdet(det);
    const EQ x(EQ(p[1] * q[2] - q[1] * p[2]) / qdet);
    const EQ y(EQ(p[2] * q[0] - q[2] * p[0]) / qdet);
    return EK::Point_2(x, y);
  }
};

using PointRepBase = CGAL::Lazy_rep<AK::Point_2, EK::Point_2, K::E2A>;
class RecipePointRep final : public PointRepBase {
 public:
  RecipePointRep(const AK::Point_2& approx, const PointRecipe& recipe) : PointRepBase(approx), recipe_(recipe) {
    this->set_depth(1);
  }
  void update_exact() const override {
    auto* p = new typename PointRepBase::Indirect(recipe_.Compute());
    this->set_at(p);
    this->set_ptr(p);
  }

 private:
  PointRecipe recipe_;
};

Point2 MakePoint(const AK::Point_2& approx, const PointRecipe& recipe) {
  return Point2(Point2::Rep(static_cast<PointRepBase*>(new RecipePointRep(approx, recipe))));
}

PointRecipe BaseRecipe(const Chart& ch) {
  PointRecipe r;
  r.pb = ch.pb;
  r.face_zplane = ch.plane_id;
  r.drop = ch.drop;
  r.a0 = ch.a0;
  r.a1 = ch.a1;
  return r;
}

// Intersection of two chart lines: a direct exact point when the chart allows it.
AK::Point_2 IntervalMeet(const Line2& p, const Line2& q);

// A direct exact point of two chart lines with a known interval approximation.
Point2 MeetWithApprox(const Chart& ch, const LineSpec& p, const LineSpec& q, const AK::Point_2& approx) {
  PointRecipe r = BaseRecipe(ch);
  r.l1 = p;
  r.l2 = q;
  return MakePoint(approx, r);
}


// The point where the ray of polygon vertex `vertex` (contour `contour` of view `view`) meets
// the chart's plane, one handle per face (both segments of the chain end there).
Point2 RayPoint(const Chart& ch, int view, int contour, int vertex, const Eigen::Vector3d& center,
                const Eigen::Vector3d& direction, const AK::Point_2& approx) {
  const std::array<int, 3> key{view, contour, vertex};
  const auto it = ch.ray_points.find(key);
  if (it != ch.ray_points.end()) return it->second;
  PointRecipe r = BaseRecipe(ch);
  r.ray = true;
  r.center = center;
  r.direction = direction;
  const Point2 p = MakePoint(approx, r);
  ch.ray_points.emplace(key, p);
  return p;
}

// ---------------------------------------------------------------------------------------------
// Interval side of the direct path: the choices LiftSegment and ClipLineToRect make (which
// constraint bounds each end) are made on intervals of the same expressions, without building
// lazy numbers (each Line2 of lazy numbers is ~35 DAG nodes, with malloc and atomic reference
// counts: most of the setup's time); when an interval decision is uncertain the caller takes
// the lazy path. Every function that computes on IA holds the rounding guard itself.

IntervalLine IntervalOf(const Line2& l) { return {CGAL::to_interval(l.a), CGAL::to_interval(l.b), CGAL::to_interval(l.c)}; }

// Which constraint bounds each end of line L (as LiftSegment's lazy loop decides, "inside" =
// a x + b y + c >= 0), with interval approximations of the two ends. Returns false when some
// decision is uncertain; *empty when the line misses the constraints' region.
// `skip_parallel`: a constraint exactly parallel to L is skipped (ClipLineToRect) instead of
// deferring to the lazy path (LiftSegment, whose lazy loop tests the side of a parallel one).
bool ChooseEnds(const IntervalLine& L, const std::vector<IntervalLine>& cons, bool skip_parallel, std::size_t* lo_k,
                std::size_t* hi_k, AK::Point_2* lo_q, AK::Point_2* hi_q, bool* empty) {
  CGAL::Protect_FPU_rounding<true> guard;
  *empty = false;
  const IA vx = L.b, vy = -L.a;
  bool have_lo = false, have_hi = false;
  IA lo_t(0), hi_t(0), lo_x(0), lo_y(0), hi_x(0), hi_y(0);  // set before use (have_lo / have_hi)
  for (std::size_t k = 0; k < cons.size(); ++k) {
    const IntervalLine& g = cons[k];
    const IA den = g.a * vx + g.b * vy;
    if (skip_parallel && den.inf() == 0.0 && den.sup() == 0.0) continue;  // exactly parallel
    if (!(den.inf() > 0.0) && !(den.sup() < 0.0)) return false;  // parallel or uncertain
    const IA det = L.a * g.b - g.a * L.b;
    if (!(det.inf() > 0.0) && !(det.sup() < 0.0)) return false;
    const IA x = (L.b * g.c - g.b * L.c) / det, y = (L.c * g.a - g.c * L.a) / det;
    const IA t = x * vx + y * vy;
    if (den.inf() > 0.0) {
      bool take = !have_lo;
      if (have_lo) {
        if (t.inf() > lo_t.sup()) take = true;
        else if (!(t.sup() <= lo_t.inf())) return false;
      }
      if (take) {
        lo_t = t;
        lo_x = x;
        lo_y = y;
        *lo_k = k;
        have_lo = true;
      }
    } else {
      bool take = !have_hi;
      if (have_hi) {
        if (t.sup() < hi_t.inf()) take = true;
        else if (!(t.inf() >= hi_t.sup())) return false;
      }
      if (take) {
        hi_t = t;
        hi_x = x;
        hi_y = y;
        *hi_k = k;
        have_hi = true;
      }
    }
  }
  if (!have_lo || !have_hi) {
    *empty = true;
    return true;
  }
  if (lo_t.inf() >= hi_t.sup()) {
    *empty = true;
    return true;
  }
  if (!(lo_t.sup() < hi_t.inf())) return false;
  *lo_q = AK::Point_2(lo_x, lo_y);
  *hi_q = AK::Point_2(hi_x, hi_y);
  return true;
}

// Interval approximation of the intersection of two lines (the whole plane when uncertain).
AK::Point_2 IntervalMeet(const Line2& p, const Line2& q) {
  const IntervalLine a = IntervalOf(p), b = IntervalOf(q);
  CGAL::Protect_FPU_rounding<true> guard;
  const IA det = a.a * b.b - b.a * a.b;
  if (!(det.inf() > 0.0) && !(det.sup() < 0.0)) {
    const IA all(-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity());
    return AK::Point_2(all, all);
  }
  return AK::Point_2((a.b * b.c - b.b * a.c) / det, (a.c * b.a - b.c * a.a) / det);
}

CGAL::Sign SideOf(const Line2& l, const Point2& p) { return CGAL::sign(l.a * p.x() + l.b * p.y() + l.c); }

// The same sign, decided on the intervals of the line and of the point when they are certain
// (no lazy nodes: building a x + b y + c lazily was most of Clip's time); else SideOf.
CGAL::Sign FilteredSideOf(const Line2& l, const Point2& p) {
  const IntervalLine i = IntervalOf(l);
  const AK::Point_2& q = CGAL::approx(p);
  {
    CGAL::Protect_FPU_rounding<true> guard;
    const IA v = i.a * q.x() + i.b * q.y() + i.c;
    if (v.inf() > 0.0) return CGAL::POSITIVE;
    if (v.sup() < 0.0) return CGAL::NEGATIVE;
  }
  return SideOf(l, p);
}



}  // namespace

Point2 Meet(const Chart& ch, const Line2& p, const Line2& q) {
  if (!ch.direct()) return Intersect(p, q);
  PointRecipe r = BaseRecipe(ch);
  r.l1 = p.spec;
  r.l2 = q.spec;
#ifdef FVG_HULL_CHECK_RECIPES
  if (r.Compute() != CGAL::exact(Intersect(p, q))) {
    std::fprintf(stderr, "recipe mismatch: meet specs %d %d face %d\n", p.spec.zplane, q.spec.zplane, ch.plane_id);
    std::abort();
  }
#endif
  return MakePoint(IntervalMeet(p, q), r);
}

void ConvexPolygon::UpdateVertices() {
  vertices.clear();
  const std::size_t n = edges.size();
  for (std::size_t k = 0; k < n; ++k)
    vertices.push_back(chart ? Meet(*chart, edges[(k + n - 1) % n], edges[k]) : Intersect(edges[(k + n - 1) % n], edges[k]));
}

// Keeps the part with clip >= 0.
void Clip(ConvexPolygon* poly, const Line2& clip) {
  if (poly->empty()) return;
  const std::size_t n = poly->edges.size();
  std::vector<CGAL::Sign> s(n);
  bool any_neg = false, any_pos = false;
  for (std::size_t k = 0; k < n; ++k) {
    s[k] = poly->chart ? FilteredSideOf(clip, poly->vertices[k]) : SideOf(clip, poly->vertices[k]);
    any_neg |= s[k] == CGAL::NEGATIVE;
    any_pos |= s[k] == CGAL::POSITIVE;
  }
  if (!any_neg) return;
  if (!any_pos) {
    poly->edges.clear();
    poly->vertices.clear();
    return;
  }
  // First negative vertex after a non-negative one, and the last of that negative run.
  std::size_t first = 0;
  for (std::size_t k = 0; k < n; ++k)
    if (s[k] == CGAL::NEGATIVE && s[(k + n - 1) % n] != CGAL::NEGATIVE) first = k;
  std::size_t last = first;
  while (s[(last + 1) % n] == CGAL::NEGATIVE) last = (last + 1) % n;
  // Edges between negative vertices go; edge (first-1) ends at the clip line, edge (last) starts there.
  const std::size_t prev = (first + n - 1) % n;  // vertex before the run (>= 0)
  const std::size_t next = (last + 1) % n;       // vertex after the run (>= 0)
  std::vector<Line2> out;
  std::vector<int> old;  // index of each kept edge in the old polygon (-1: the clip line)
  // Walk from vertex `next` around to vertex `prev`, keeping the edges that start at kept vertices.
  // Edge k runs from vertex k to k+1. Kept: edge `last` (from the negative vertex `last` to `next`,
  // truncated) unless `next` lies on the clip line, edges next .. prev-1, and edge prev (to the
  // negative vertex `first`, truncated) unless `prev` lies on the clip line.
  auto keep = [&](std::size_t k) {
    out.push_back(poly->edges[k]);
    old.push_back(static_cast<int>(k));
  };
  if (s[next] != CGAL::ZERO) keep(last);
  for (std::size_t k = next; k != prev; k = (k + 1) % n) keep(k);
  if (s[prev] != CGAL::ZERO) keep(prev);
  out.push_back(clip);
  old.push_back(-1);
  if (out.size() < 3) {
    poly->edges.clear();
    poly->vertices.clear();
    return;
  }
  // Vertices between two edges that were consecutive before are unchanged (same handles).
  const std::size_t m = out.size();
  std::vector<Point2> vertices;
  vertices.reserve(m);
  for (std::size_t i = 0; i < m; ++i) {
    const std::size_t p = (i + m - 1) % m;
    if (old[p] >= 0 && old[i] >= 0 && static_cast<std::size_t>(old[p] + 1) % n == static_cast<std::size_t>(old[i]))
      vertices.push_back(poly->vertices[old[i]]);
    else
      vertices.push_back(poly->chart ? Meet(*poly->chart, out[p], out[i]) : Intersect(out[p], out[i]));
  }
  poly->edges = std::move(out);
  poly->vertices = std::move(vertices);
}

// Segment of cone face `plane` (view j) in the chart, clipped to the rectangle `outer` (which
// contains W with a margin, so the segment crosses W's edges transversally) and to its wedge.
// Consecutive segments of a chain share their end on the ray (one point handle): extending them
// to cross instead reopens the mesh where a third curve passes close to the shared ray.
bool LiftSegment(const Problem& pb, const Chart& ch, const std::vector<Line2>& outer, int plane, std::array<Point2, 2>* seg) {
  const PlaneDef& def = pb.planes[plane];
  const ViewData& v = pb.views[def.view];
  if (ch.direct()) {
    // The same decisions on intervals of the same expressions (no lazy numbers); the lazy code
    // below only when one of them is uncertain.
    const Eigen::Vector3d& da = DirectionAt(v, def.contour, def.edge);
    const Eigen::Vector3d& db = DirectionAt(v, def.contour, def.edge + 1);
    IntervalLine Li;
    std::vector<IntervalLine> cons;
    bool ok = false;
    {
      CGAL::Protect_FPU_rounding<true> guard;
      const std::array<IA, 3> nf{CGAL::to_interval(ch.plane.n[0]), CGAL::to_interval(ch.plane.n[1]), CGAL::to_interval(ch.plane.n[2])};
      const IA hf = CGAL::to_interval(ch.plane.h);
      const int dr = ch.drop;
      auto restrict = [&](const PlaneCoefficients<IA>& m) {
        IntervalLine l{m.n[ch.a0] * nf[dr] - m.n[dr] * nf[ch.a0], m.n[ch.a1] * nf[dr] - m.n[dr] * nf[ch.a1], m.h * nf[dr] - m.n[dr] * hf};
        if (ch.sign < 0) l = {-l.a, -l.b, -l.c};
        return l;
      };
      Li = restrict(ConePlane<IA>(da, db, v.center));
      for (const Line2& o : outer) cons.push_back(IntervalOf(o));
      const auto wedge = WedgePlanes<IA>(da, db, v.center);
      cons.push_back(restrict(wedge[0]));
      cons.push_back(restrict(wedge[1]));
      ok = !(Li.a.inf() <= 0.0 && Li.a.sup() >= 0.0 && Li.b.inf() <= 0.0 && Li.b.sup() >= 0.0);
    }
    std::size_t lo_k = 0, hi_k = 0;
    AK::Point_2 lq, hq;
    bool empty = false;
    if (ok && ChooseEnds(Li, cons, false, &lo_k, &hi_k, &lq, &hq, &empty)) {
      if (empty) return false;
      auto end_point = [&](std::size_t k, const AK::Point_2& q) {
        if (k < outer.size()) {
          LineSpec own;
          own.zplane = plane;
          return MeetWithApprox(ch, own, outer[k].spec, q);
        }
        const bool ray_b = k == outer.size();  // ga: alpha = 0
        const int nv = static_cast<int>(v.directions[def.contour].size());
        const int vertex = ray_b ? (def.edge + 1) % nv : def.edge;
        return RayPoint(ch, def.view, def.contour, vertex, v.center, ray_b ? db : da, q);
      };
      *seg = {end_point(lo_k, lq), end_point(hi_k, hq)};
      return true;
    }
  }
  const ExactPlane ep = MakeExactPlane(pb, plane);
  const Line2 L = Restrict(ch, ep.n, ep.h, plane, plane);
  if (CGAL::sign(L.a) == CGAL::ZERO && CGAL::sign(L.b) == CGAL::ZERO) return false;  // parallel planes
  // Wedge: X - C = alpha d_a + beta d_b with alpha, beta >= 0.
  const Eigen::Vector3d& da = DirectionAt(v, def.contour, def.edge);
  const Eigen::Vector3d& db = DirectionAt(v, def.contour, def.edge + 1);
  const auto wedge = WedgePlanesOf<FT>(pb, plane);  // (X-C).ga = alpha |n|^2, (X-C).gb = beta |n|^2
  std::vector<Line2> constraints = outer;
  // label 1: wedge bound (ga: alpha = 0 through ray b; gb: beta = 0 through ray a)
  constraints.push_back(Restrict(ch, wedge[0].n, wedge[0].h, 1, pb.aux_base + 2 * plane));
  constraints.push_back(Restrict(ch, wedge[1].n, wedge[1].h, 1, pb.aux_base + 2 * plane + 1));
  const FT vx = L.b, vy = -L.a;  // direction of L
  bool have_lo = false, have_hi = false, lo_wedge = false, hi_wedge = false;
  Point2 lo, hi;
  FT lo_t, hi_t;
  std::size_t lo_k = 0, hi_k = 0;  // constraint index of each end
  for (std::size_t k = 0; k < constraints.size(); ++k) {
    const Line2& g = constraints[k];
    const FT den = g.a * vx + g.b * vy;
    const CGAL::Sign sd = CGAL::sign(den);
    if (sd == CGAL::ZERO) {
      // Parallel: the constraint's value is constant along L.
      CGAL::Sign val;
      if (CGAL::sign(L.a) != CGAL::ZERO)
        val = CGAL::Sign(CGAL::sign(g.c * L.a - g.a * L.c) * CGAL::sign(L.a));
      else
        val = CGAL::Sign(CGAL::sign(g.c * L.b - g.b * L.c) * CGAL::sign(L.b));
      if (val == CGAL::NEGATIVE) return false;
      continue;
    }
    const Point2 q = Intersect(L, g);
    const FT t = q.x() * vx + q.y() * vy;
    if (sd == CGAL::POSITIVE) {
      if (!have_lo || t > lo_t) {
        lo = q;
        lo_t = t;
        have_lo = true;
        lo_wedge = g.label == 1;
        lo_k = k;
      }
    } else {
      if (!have_hi || t < hi_t) {
        hi = q;
        hi_t = t;
        have_hi = true;
        hi_wedge = g.label == 1;
        hi_k = k;
      }
    }
  }
  if (!have_lo || !have_hi || !(lo_t < hi_t)) return false;
  if (ch.direct()) {
    // Ends on a ray are shared with the neighbouring segment of the chain: one handle each.
    auto end_point = [&](const Point2& lazy, std::size_t k, bool wedge) {
      if (!wedge) return Meet(ch, L, constraints[k]);
      const bool ray_b = k == outer.size();  // ga: alpha = 0
      const int n = static_cast<int>(v.directions[def.contour].size());
      const int vertex = ray_b ? (def.edge + 1) % n : def.edge;
      return RayPoint(ch, def.view, def.contour, vertex, v.center, ray_b ? db : da, CGAL::approx(lazy));
    };
    lo = end_point(lo, lo_k, lo_wedge);
    hi = end_point(hi, hi_k, hi_wedge);
  }
  // The point handles themselves (a Segment_2 would hand out new lazy vertex nodes).
  *seg = {lo, hi};
  return true;
}

bool ClipLineToRect(const Chart& ch, const Line2& L, const std::vector<Line2>& outer, std::array<Point2, 2>* seg) {
  if (ch.direct()) {
    std::vector<IntervalLine> cons;
    for (const Line2& o : outer) cons.push_back(IntervalOf(o));
    std::size_t lo_k = 0, hi_k = 0;
    AK::Point_2 lq, hq;
    bool empty = false;
    if (ChooseEnds(IntervalOf(L), cons, true, &lo_k, &hi_k, &lq, &hq, &empty)) {
      if (empty) return false;
      *seg = {MeetWithApprox(ch, L.spec, outer[lo_k].spec, lq), MeetWithApprox(ch, L.spec, outer[hi_k].spec, hq)};
      return true;
    }
  }
  const FT vx = L.b, vy = -L.a;
  bool have_lo = false, have_hi = false;
  Point2 lo, hi;
  FT lo_t, hi_t;
  const Line2 *lo_g = nullptr, *hi_g = nullptr;
  for (const Line2& g : outer) {
    const FT den = g.a * vx + g.b * vy;
    const CGAL::Sign sd = CGAL::sign(den);
    if (sd == CGAL::ZERO) continue;  // parallel to a rectangle side (the other pair bounds it)
    const Point2 q = Intersect(L, g);
    const FT t = q.x() * vx + q.y() * vy;
    if (sd == CGAL::POSITIVE) {
      if (!have_lo || t > lo_t) { lo = q; lo_t = t; have_lo = true; lo_g = &g; }
    } else {
      if (!have_hi || t < hi_t) { hi = q; hi_t = t; have_hi = true; hi_g = &g; }
    }
  }
  if (!have_lo || !have_hi || !(lo_t < hi_t)) return false;
  if (ch.direct()) {
    lo = Meet(ch, L, *lo_g);
    hi = Meet(ch, L, *hi_g);
  }
  *seg = {lo, hi};
  return true;
}

}  // namespace fvg::hull_detail::faces
