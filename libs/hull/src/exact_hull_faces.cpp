// Exact visual hull, per-face algorithm (see exact_hull.h and docs/exact-hull.md).
// The only translation unit with CGAL's 2D arrangement and constrained triangulation.
#include <CGAL/Arr_consolidated_curve_data_traits_2.h>
#include <CGAL/Arr_naive_point_location.h>
#include <CGAL/Arr_segment_traits_2.h>
#include <CGAL/Arrangement_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Mpzf.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <climits>
#include <cstdint>
#include <cstdio>
#include <array>
#include <cmath>
#include <limits>
#include <list>
#include <map>
#include <unordered_map>

#include "fvg/core/error.h"
#include "fvg/core/progress.h"
#include "fvg/hull/exact_hull.h"
#include "mark_domains.h"

namespace fvg {
namespace {

using K = CGAL::Exact_predicates_exact_constructions_kernel;
using FT = K::FT;
using Point2 = K::Point_2;
using Segment2 = K::Segment_2;
// One and the same lazy point (shared representation). Not CGAL::identical: for a Point_2 the
// generic template identical(const T&, const T&) is chosen, which compares object addresses.
bool SameHandle(const Point2& p, const Point2& q) {
  return static_cast<const CGAL::Handle&>(p).identical(static_cast<const CGAL::Handle&>(q));
}
// Segment traits whose point comparisons answer "equal" for one and the same point handle
// without evaluating it: consecutive segments of a chain share their end on a ray (one handle,
// see RayPoint), and the sweep compares those ends all the time; equal exact values behind
// different handles still go through the exact comparison.
struct SegTraits : public CGAL::Arr_segment_traits_2<K> {
  class Compare_xy_2 {
   public:
    CGAL::Comparison_result operator()(const Point2& p, const Point2& q) const {
      if (SameHandle(p, q)) return CGAL::EQUAL;
      return K().compare_xy_2_object()(p, q);
    }
  };
  Compare_xy_2 compare_xy_2_object() const { return Compare_xy_2(); }
  class Compare_x_2 {
   public:
    CGAL::Comparison_result operator()(const Point2& p, const Point2& q) const {
      if (SameHandle(p, q)) return CGAL::EQUAL;
      return K().compare_x_2_object()(p, q);
    }
  };
  Compare_x_2 compare_x_2_object() const { return Compare_x_2(); }
  // Two segments with one and the same endpoint handle that are not collinear meet only there:
  // report that point itself. CGAL's functor would construct the crossing of the two supporting
  // lines, a new lazy point equal to an event point, which the sweep then compares with the
  // current event and so evaluates exactly (both segments of a chain start or end at their
  // shared ray point, and so do a W edge line's pieces and the segments that end on it).
  class Intersect_2 {
   public:
    explicit Intersect_2(const SegTraits& traits) : traits_(traits) {}
    template <typename OutputIterator>
    OutputIterator operator()(const X_monotone_curve_2& cv1, const X_monotone_curve_2& cv2, OutputIterator oi) const {
      const Point2* shared = nullptr;
      const Point2* other2 = nullptr;  // cv2's other endpoint
      for (const Point2* p : {&cv1.left(), &cv1.right()}) {
        if (SameHandle(*p, cv2.left())) {
          shared = p;
          other2 = &cv2.right();
        } else if (SameHandle(*p, cv2.right())) {
          shared = p;
          other2 = &cv2.left();
        }
        if (shared) break;
      }
      if (shared != nullptr && K().orientation_2_object()(cv1.left(), cv1.right(), *other2) != CGAL::COLLINEAR) {
        using Intersection_point = std::pair<Point2, Multiplicity>;
        *oi++ = boost::variant<Intersection_point, X_monotone_curve_2>(Intersection_point(*shared, 1));
        return oi;
      }
      return traits_.CGAL::Arr_segment_traits_2<K>::intersect_2_object()(cv1, cv2, oi);
    }

   private:
    const SegTraits& traits_;
  };
  Intersect_2 intersect_2_object() const { return Intersect_2(*this); }
};
using Traits = CGAL::Arr_consolidated_curve_data_traits_2<SegTraits, int>;
using Arrangement = CGAL::Arrangement_2<Traits>;

using CDT = hull_detail::NestingCdt<K>;

// Exact numbers computed directly from the input doubles (see "Exact points" below).
using Zf = CGAL::Mpzf;            // exact ring arithmetic on doubles: no division, no gcd
using AK = K::Approximate_kernel;  // interval points
using EK = K::Exact_kernel;        // rational points (mpq)
using EQ = EK::FT;

// ---------------------------------------------------------------------------------------------
// Double-precision description of the input (shared read-only by all face tasks; exact numbers
// are created from these doubles inside each task, so tasks share no CGAL object).

enum class PlaneKind { kCone, kBox, kNear, kFrustum };

struct PlaneDef {
  PlaneKind kind = PlaneKind::kCone;
  int view = -1;     // cone / near: the camera
  int contour = -1;  // cone
  int edge = -1;     // cone: edge k from vertex k to k+1
  int box_axis = -1; // box: axis, box_upper: max (true) or min face; frustum: corner index
  bool box_upper = false;
};

struct ViewData {
  Eigen::Vector3d center;
  Eigen::Matrix3d rotation;  // cam_from_world rotation
  Eigen::Vector3d axis;      // optical axis (world)
  bool inverted = false;
  std::vector<std::vector<Eigen::Vector2d>> normalized;  // per contour, normalized coordinates
  std::vector<std::vector<Eigen::Vector3d>> directions;  // per contour, world ray directions
  std::vector<int> contour_first_plane;
  // Culling: every edge (normalized coordinates) with its plane id, bucketed on a grid.
  std::vector<std::array<Eigen::Vector2d, 2>> edges;
  std::vector<int> edge_plane;
  Eigen::Vector2d grid_min, grid_cell;
  int grid_n = 1;
  std::vector<std::vector<int>> grid;
  double near_depth = 0.0;
  bool near_cuts = false;
  int near_plane = -1;
  // Convex hull of the region's polygon vertices (counter-clockwise): every point of the region
  // inside the box lies on the positive side of each plane through C spanned by (da, db).
  // label = the polygon edge's plane when the hull edge is a polygon edge, else kFake.
  struct HullPlane {
    Eigen::Vector3d da, db;
    int label;
  };
  std::vector<HullPlane> hull;
  std::vector<char> edge_on_hull;  // per edge (index into `edges`): its plane is a hull plane
  bool cut_by_frustum = false;
  std::array<Eigen::Vector3d, 4> frustum;
};

constexpr int kFake = -2;                 // label of a hull plane that is no polygon edge
constexpr int kFakeCode = INT32_MIN;      // its code in arrangement curve data

struct Problem {
  std::vector<ViewData> views;
  std::vector<PlaneDef> planes;
  // Polygon edges of one view on the same image line span the same plane: one id for all of them
  // in vertex keys (the smallest), so a vertex on that plane is named alike from every face.
  std::vector<int> canonical;
  AxisBox box;
  std::vector<int> bounding_planes;  // box planes + near planes that cut the box
  // Exact coefficients (n, h0) of every plane id, then of the two wedge planes of every cone
  // plane id p (entries aux_base + 2p: alpha = 0, contains ray b; aux_base + 2p + 1: beta = 0,
  // contains ray a), computed once from the input doubles.
  struct ZPlane {
    std::array<Zf, 3> n;
    Zf h0;
  };
  std::vector<ZPlane> zplanes;
  // The same planes in double (n, h0) for conservative skipping tests only.
  std::vector<std::array<double, 4>> dplanes;
  int aux_base = 0;
  // Exact points of the arrangements evaluated from the input doubles (ExactHullOptions::
  // direct_exact_points) instead of through CGAL's lazy construction DAGs.
  bool direct_points = true;
};

// Exact plane n.X + h0 = 0, outward normal n: the solid side is n.X + h0 <= 0 for box / near
// planes; for cone planes n = d_a x d_b and the cone's region side is n.(X - C) > 0.
struct ExactPlane {
  std::array<FT, 3> n;
  FT h0;
};

// Double approximation without forcing exact evaluation (CGAL::to_double may compute exactly).
// The interval's midpoint when it is tight; otherwise the exact value (cheap for the direct
// exact points; their intervals, from the lazy lines' intervals, can be wide where two lines are
// nearly parallel, and the double-precision culling, hull-plane skipping, seeds and the outer
// rectangle below rely on these approximations). `abs_tol`: a width that is tight enough in
// absolute terms (coordinates near 0, where the relative test fails and the exact evaluation of
// a seed's or a corner's DAG cost ~6 % of the time; ProcessFace passes 1e-11 x the box's scale,
// far below the 1e-9 margins of those double-precision steps).
double Approx(const FT& x, double abs_tol = 0.0) {
  const std::pair<double, double> i = CGAL::to_interval(x);
  const double width = i.second - i.first;
  if (width <= std::max(1e-11 * std::max(std::abs(i.first), std::abs(i.second)), abs_tol))
    return 0.5 * (i.first + i.second);
  return CGAL::to_double(x.exact());
}

FT Dot(const std::array<FT, 3>& a, const Eigen::Vector3d& b) { return a[0] * b.x() + a[1] * b.y() + a[2] * b.z(); }

std::array<FT, 3> Cross(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const FT ax(a.x()), ay(a.y()), az(a.z()), bx(b.x()), by(b.y()), bz(b.z());
  return {ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx};
}

std::array<FT, 3> Cross(const Eigen::Vector3d& a, const std::array<FT, 3>& b) {
  const FT ax(a.x()), ay(a.y()), az(a.z());
  return {ay * b[2] - az * b[1], az * b[0] - ax * b[2], ax * b[1] - ay * b[0]};
}

std::array<FT, 3> Cross(const std::array<FT, 3>& a, const Eigen::Vector3d& b) {
  const FT bx(b.x()), by(b.y()), bz(b.z());
  return {a[1] * bz - a[2] * by, a[2] * bx - a[0] * bz, a[0] * by - a[1] * bx};
}

const Eigen::Vector3d& DirectionAt(const ViewData& v, int contour, int k) {
  const auto& d = v.directions[contour];
  const int n = static_cast<int>(d.size());
  return d[((k % n) + n) % n];
}

ExactPlane MakeExactPlane(const Problem& pb, int id) {
  const PlaneDef& def = pb.planes[id];
  ExactPlane p;
  if (def.kind == PlaneKind::kCone) {
    const ViewData& v = pb.views[def.view];
    p.n = Cross(DirectionAt(v, def.contour, def.edge), DirectionAt(v, def.contour, def.edge + 1));
    p.h0 = -Dot(p.n, v.center);
  } else if (def.kind == PlaneKind::kBox) {
    const double s = def.box_upper ? 1.0 : -1.0;
    p.n = {FT(0), FT(0), FT(0)};
    p.n[def.box_axis] = FT(s);
    p.h0 = FT(def.box_upper ? -pb.box.max[def.box_axis] : pb.box.min[def.box_axis]);
  } else if (def.kind == PlaneKind::kFrustum) {
    // Image frustum side of camera j through corners k, k+1; outward = -(d_k x d_k+1).
    const ViewData& v = pb.views[def.view];
    const std::array<FT, 3> m = Cross(v.frustum[def.box_axis], v.frustum[(def.box_axis + 1) % 4]);
    p.n = {-m[0], -m[1], -m[2]};
    p.h0 = Dot(m, v.center);
  } else {
    // Near plane of camera j: a.(X - C) = near; solid side a.(X - C) >= near; outward n = -a.
    const ViewData& v = pb.views[def.view];
    p.n = {FT(-v.axis.x()), FT(-v.axis.y()), FT(-v.axis.z())};
    p.h0 = FT(v.axis.x()) * v.center.x() + FT(v.axis.y()) * v.center.y() + FT(v.axis.z()) * v.center.z() +
           FT(v.near_depth);
  }
  return p;
}

// 2D chart of a plane: drop the dominant axis, keep (a0, a1) so that counter-clockwise in the
// chart is counter-clockwise seen from the side the normal points to.
struct Chart {
  ExactPlane plane;
  int drop = 2, a0 = 0, a1 = 1;
  int sign = 1;  // sign of n[drop]
  Eigen::Vector3d n_dbl;
  double h0_dbl = 0.0;
  // Direct exact points (Problem::direct_points): the problem, this chart's plane id, the
  // shared ray points of this face (one handle per polygon vertex, see LiftSegment) and the
  // plane's rational coefficients for LiftExact.
  const Problem* pb = nullptr;
  int plane_id = -1;
  mutable std::map<std::array<int, 3>, Point2> ray_points;
  mutable std::vector<EQ> plane_q;
  bool direct() const { return pb != nullptr && pb->direct_points; }
};

Chart MakeChart(const ExactPlane& plane, const Problem* pb = nullptr, int plane_id = -1) {
  Chart c;
  c.plane = plane;
  c.pb = pb;
  c.plane_id = plane_id;
  for (int k = 0; k < 3; ++k) c.n_dbl[k] = Approx(plane.n[k]);
  c.h0_dbl = Approx(plane.h0);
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
      c.plane_q = {EQ(z.n[0]), EQ(z.n[1]), EQ(z.n[2]), EQ(z.h0)};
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
  const FT z = -(n[c.a0] * p.x() + n[c.a1] * p.y() + c.plane.h0) / n[c.drop];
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
      const Zf hf = -f.h0, hp = -p.h0, hq = -q.h0;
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
  X[c.drop] = -(c.n_dbl[c.a0] * x + c.n_dbl[c.a1] * y + c.h0_dbl) / c.n_dbl[c.drop];
  return X;
}

// How to compute a line exactly from the input doubles: the restriction of exact plane
// `zplane` (index into Problem::zplanes) to the chart, or (zplane < 0) a x + b y + c = 0 with
// the double coefficients `dbl`.
struct LineSpec {
  int zplane = -1;
  std::array<double, 3> dbl{0.0, 0.0, 0.0};
};

// Line a x + b y + c = 0 in a chart; "inside" is a x + b y + c >= 0; direction (b, -a).
struct Line2 {
  FT a, b, c;
  int label = -1;  // plane id
  LineSpec spec;
};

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
  l.c = m0 * n[dr] - m[dr] * ch.plane.h0;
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

// Arrangement curve data: plane id (>= 0) for lifted segments, -(label + 1) for the boundary of
// W, kFakeCode for W edges on fake hull planes.
int BoundaryCode(int label) { return label >= 0 ? -label - 1 : kFakeCode; }
bool IsBoundaryCode(int d) { return d < 0; }
int PlaneOfCode(int d) { return d >= 0 ? d : (d == kFakeCode ? -1 : -d - 1); }

Point2 Intersect(const Line2& p, const Line2& q) {
  const FT det = p.a * q.b - q.a * p.b;
  return Point2((p.b * q.c - q.b * p.c) / det, (p.c * q.a - q.c * p.a) / det);
}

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
    return {m.n[a0] * nd - m.n[drop] * f.n[a0], m.n[a1] * nd - m.n[drop] * f.n[a1], m.h0 * nd - m.n[drop] * f.h0};
  }

  EK::Point_2 Compute() const {
    if (ray) {
      const Problem::ZPlane& f = pb->zplanes[face_zplane];
      const Zf cx(center.x()), cy(center.y()), cz(center.z());
      const Zf num = -(f.n[0] * cx + f.n[1] * cy + f.n[2] * cz + f.h0);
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
using IA = CGAL::Interval_nt<false>;
struct IntervalLine {
  IA a, b, c;
};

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

// Convex polygon as its edge lines in counter-clockwise order; vertex k = edge(k-1) x edge(k).
struct ConvexPolygon {
  std::vector<Line2> edges;
  std::vector<Point2> vertices;
  const Chart* chart = nullptr;
  void UpdateVertices() {
    vertices.clear();
    const std::size_t n = edges.size();
    for (std::size_t k = 0; k < n; ++k)
      vertices.push_back(chart ? Meet(*chart, edges[(k + n - 1) % n], edges[k]) : Intersect(edges[(k + n - 1) % n], edges[k]));
  }
  bool empty() const { return edges.size() < 3; }
};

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

// ---------------------------------------------------------------------------------------------

struct FaceOutput {
  std::vector<std::vector<int>> keys;  // per local vertex: sorted plane ids it lies on
  std::vector<Eigen::Vector3d> positions;
  std::vector<std::array<int, 3>> triangles;
  std::size_t segments = 0;
};

struct Candidate {
  int plane = -1;
  int own_view = -1;   // cone faces: the view whose other planes are not tested
  bool outward_positive = false;  // outward normal = +n (else -n)
};

// Even-odd test of normalized point q against view v's polygons; false `reliable` when q is
// within `tol` of an edge.
bool InsideView(const ViewData& v, const Eigen::Vector3d& X, bool* reliable) {
  const Eigen::Vector3d p = v.rotation * (X - v.center);
  *reliable = true;
  if (!(p.z() > 0.0)) return false;
  const double x = p.x() / p.z(), y = p.y() / p.z();
  const double tol2 = 1e-18;
  bool odd = false;
  for (const auto& e : v.edges) {
    const Eigen::Vector2d& a = e[0];
    const Eigen::Vector2d& b = e[1];
    const Eigen::Vector2d ab = b - a, aq = Eigen::Vector2d(x, y) - a;
    const double t = std::clamp(aq.dot(ab) / std::max(ab.squaredNorm(), 1e-300), 0.0, 1.0);
    if ((aq - t * ab).squaredNorm() < tol2) *reliable = false;
    if ((a.y() > y) != (b.y() > y) && x < (b.x() - a.x()) * (y - a.y()) / (b.y() - a.y()) + a.x()) odd = !odd;
  }
  return odd != v.inverted;
}

// Candidate edges of view v that may cross the convex polygon `poly` (normalized coordinates).
void CullEdges(const ViewData& v, const std::vector<Eigen::Vector2d>& poly, std::vector<int>* out,
               std::vector<int>* stamp, int stamp_value) {
  out->clear();
  Eigen::Vector2d lo = poly[0], hi = poly[0];
  for (const auto& p : poly) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double margin = 1e-9 * (1.0 + std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff()));
  lo.array() -= margin;
  hi.array() += margin;
  auto cell = [&](double c, int axis) {
    return std::clamp(static_cast<int>(std::floor((c - v.grid_min[axis]) / v.grid_cell[axis])), 0, v.grid_n - 1);
  };
  const int x0 = cell(lo.x(), 0), x1 = cell(hi.x(), 0), y0 = cell(lo.y(), 1), y1 = cell(hi.y(), 1);
  const std::size_t n = poly.size();
  for (int gy = y0; gy <= y1; ++gy) {
    for (int gx = x0; gx <= x1; ++gx) {
      for (int e : v.grid[gy * v.grid_n + gx]) {
        if ((*stamp)[e] == stamp_value) continue;
        (*stamp)[e] = stamp_value;
        const Eigen::Vector2d& a = v.edges[e][0];
        const Eigen::Vector2d& b = v.edges[e][1];
        if (std::max(a.x(), b.x()) < lo.x() || std::min(a.x(), b.x()) > hi.x() ||
            std::max(a.y(), b.y()) < lo.y() || std::min(a.y(), b.y()) > hi.y())
          continue;
        // Separating axes: the polygon's edges (counter-clockwise or clockwise: test both signs
        // by the polygon's orientation) and the segment's normal.
        bool separated = false;
        double orient = 0.0;
        for (std::size_t k = 0; k < n; ++k) {
          const Eigen::Vector2d& p = poly[k];
          const Eigen::Vector2d& q = poly[(k + 1) % n];
          orient += p.x() * q.y() - q.x() * p.y();
        }
        const double sgn = orient >= 0.0 ? 1.0 : -1.0;
        for (std::size_t k = 0; k < n && !separated; ++k) {
          const Eigen::Vector2d& p = poly[k];
          const Eigen::Vector2d& q = poly[(k + 1) % n];
          const Eigen::Vector2d d = q - p;
          const double len = d.norm();
          if (len == 0.0) continue;
          auto side = [&](const Eigen::Vector2d& r) { return sgn * (d.x() * (r.y() - p.y()) - d.y() * (r.x() - p.x())) / len; };
          if (side(a) < -margin && side(b) < -margin) separated = true;
        }
        if (!separated) {
          const Eigen::Vector2d d = b - a;
          const double len = d.norm();
          if (len > 0.0) {
            bool all_pos = true, all_neg = true;
            for (const auto& r : poly) {
              const double s = (d.x() * (r.y() - a.y()) - d.y() * (r.x() - a.x())) / len;
              all_pos &= s > margin;
              all_neg &= s < -margin;
            }
            separated = all_pos || all_neg;
          }
        }
        if (!separated) out->push_back(e);
      }
    }
  }
}

// Segment of cone face `plane` (view j) in the chart, clipped to the rectangle `outer` (which
// contains W with a margin, so the segment crosses W's edges transversally) and to its wedge.
// `eps_len` is unused: extending the ends on the wedge's rays by it (so that consecutive
// segments of a chain cross instead of sharing an endpoint, which forces exact evaluation in
// the sweep) was tried in session 2 and re-opened the mesh where a third curve passes close to
// the shared ray.
bool LiftSegment(const Problem& pb, const Chart& ch, const std::vector<Line2>& outer, int plane, double eps_len,
                 SegTraits::X_monotone_curve_2* seg) {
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
      auto i3 = [](const Eigen::Vector3d& a) { return std::array<IA, 3>{IA(a.x()), IA(a.y()), IA(a.z())}; };
      auto cross = [](const std::array<IA, 3>& a, const std::array<IA, 3>& b) {
        return std::array<IA, 3>{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
      };
      auto dot = [](const std::array<IA, 3>& a, const std::array<IA, 3>& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
      const std::array<IA, 3> nf{CGAL::to_interval(ch.plane.n[0]), CGAL::to_interval(ch.plane.n[1]), CGAL::to_interval(ch.plane.n[2])};
      const IA hf = CGAL::to_interval(ch.plane.h0);
      const int dr = ch.drop;
      auto restrict = [&](const std::array<IA, 3>& m, const IA& m0) {
        IntervalLine l{m[ch.a0] * nf[dr] - m[dr] * nf[ch.a0], m[ch.a1] * nf[dr] - m[dr] * nf[ch.a1], m0 * nf[dr] - m[dr] * hf};
        if (ch.sign < 0) l = {-l.a, -l.b, -l.c};
        return l;
      };
      const std::array<IA, 3> A = i3(da), B = i3(db), C = i3(v.center);
      const std::array<IA, 3> n = cross(A, B);
      Li = restrict(n, -dot(n, C));
      for (const Line2& o : outer) cons.push_back(IntervalOf(o));
      const std::array<IA, 3> ga = cross(B, n), gb = cross(n, A);
      cons.push_back(restrict(ga, -dot(ga, C)));
      cons.push_back(restrict(gb, -dot(gb, C)));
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
      *seg = SegTraits::X_monotone_curve_2(end_point(lo_k, lq), end_point(hi_k, hq));
      return true;
    }
  }
  const ExactPlane ep = MakeExactPlane(pb, plane);
  const Line2 L = Restrict(ch, ep.n, ep.h0, plane, plane);
  if (CGAL::sign(L.a) == CGAL::ZERO && CGAL::sign(L.b) == CGAL::ZERO) return false;  // parallel planes
  // Wedge: X - C = alpha d_a + beta d_b with alpha, beta >= 0.
  const Eigen::Vector3d& da = DirectionAt(v, def.contour, def.edge);
  const Eigen::Vector3d& db = DirectionAt(v, def.contour, def.edge + 1);
  const std::array<FT, 3> ga = Cross(db, ep.n);  // (X-C).ga = alpha |n|^2
  const std::array<FT, 3> gb = Cross(ep.n, da);  // (X-C).gb = beta |n|^2
  std::vector<Line2> constraints = outer;
  // label 1: wedge bound (ga: alpha = 0 through ray b; gb: beta = 0 through ray a)
  constraints.push_back(Restrict(ch, ga, -Dot(ga, v.center), 1, pb.aux_base + 2 * plane));
  constraints.push_back(Restrict(ch, gb, -Dot(gb, v.center), 1, pb.aux_base + 2 * plane + 1));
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
  (void)eps_len;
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
  // From the point handles themselves (a Segment_2 would hand out new lazy vertex nodes).
  *seg = SegTraits::X_monotone_curve_2(lo, hi);
  return true;
}

bool ClipLineToRect(const Chart& ch, const Line2& L, const std::vector<Line2>& outer, SegTraits::X_monotone_curve_2* seg) {
  if (ch.direct()) {
    std::vector<IntervalLine> cons;
    for (const Line2& o : outer) cons.push_back(IntervalOf(o));
    std::size_t lo_k = 0, hi_k = 0;
    AK::Point_2 lq, hq;
    bool empty = false;
    if (ChooseEnds(IntervalOf(L), cons, true, &lo_k, &hi_k, &lq, &hq, &empty)) {
      if (empty) return false;
      *seg = SegTraits::X_monotone_curve_2(MeetWithApprox(ch, L.spec, outer[lo_k].spec, lq),
                                           MeetWithApprox(ch, L.spec, outer[hi_k].spec, hq));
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
  *seg = SegTraits::X_monotone_curve_2(lo, hi);
  return true;
}

FaceOutput ProcessFace(const Problem& pb, const Candidate& cand) {
  FaceOutput out;
  const ExactPlane plane = MakeExactPlane(pb, cand.plane);
  const Chart ch = MakeChart(plane, &pb, cand.plane);
  const PlaneDef& def = pb.planes[cand.plane];
  const double approx_tol =
      1e-11 * std::max(pb.box.min.cwiseAbs().maxCoeff(), pb.box.max.cwiseAbs().maxCoeff());

  // W: the chart rectangle of the box, clipped by the bounding planes and the face's wedge.
  ConvexPolygon W;
  if (ch.direct()) W.chart = &ch;
  {
    const double x0 = pb.box.min[ch.a0], x1 = pb.box.max[ch.a0];
    const double y0 = pb.box.min[ch.a1], y1 = pb.box.max[ch.a1];
    const double mx = 0.5 * (x1 - x0) + 1.0, my = 0.5 * (y1 - y0) + 1.0;
    const double X0 = x0 - mx, X1 = x1 + mx, Y0 = y0 - my, Y1 = y1 + my;
    W.edges = {DoubleLine(0, 1, -Y0, -1), DoubleLine(-1, 0, X1, -1), DoubleLine(0, -1, Y1, -1),
               DoubleLine(1, 0, -X0, -1)};
    W.UpdateVertices();
  }
  // W's corners in double, for skipping bounding planes that W lies clearly inside of (most
  // near and frustum planes): the clip would keep W unchanged, so nothing exact is built.
  std::vector<Eigen::Vector3d> w3_bound;
  bool w3_bound_valid = false;
  for (int bp : pb.bounding_planes) {
    if (bp == cand.plane) continue;
    if (ch.direct()) {
      if (!w3_bound_valid) {
        w3_bound.clear();
        for (const Point2& p : W.vertices) w3_bound.push_back(Lift(ch, Approx(p.x(), approx_tol), Approx(p.y(), approx_tol)));
        w3_bound_valid = true;
      }
      const std::array<double, 4>& d = pb.dplanes[bp];
      const Eigen::Vector3d nd(d[0], d[1], d[2]);
      bool clearly_inside = true;
      for (const Eigen::Vector3d& X : w3_bound)
        if (!(nd.dot(X) + d[3] < -1e-9 * (nd.norm() * X.norm() + std::abs(d[3])))) {
          clearly_inside = false;
          break;
        }
      if (clearly_inside) continue;
      w3_bound_valid = false;
    }
    const ExactPlane e = MakeExactPlane(pb, bp);
    Line2 l = Negated(Restrict(ch, e.n, e.h0, bp, bp));  // keep n.X + h0 <= 0
    if (CGAL::sign(l.a) == CGAL::ZERO && CGAL::sign(l.b) == CGAL::ZERO) {
      if (CGAL::sign(l.c) == CGAL::NEGATIVE) return out;  // the whole plane is outside
      continue;
    }
    Clip(&W, l);
    if (W.empty()) return out;
  }
  if (def.kind == PlaneKind::kCone) {
    const ViewData& v = pb.views[def.view];
    const Eigen::Vector3d& da = DirectionAt(v, def.contour, def.edge);
    const Eigen::Vector3d& db = DirectionAt(v, def.contour, def.edge + 1);
    const std::array<FT, 3> ga = Cross(db, plane.n);
    const std::array<FT, 3> gb = Cross(plane.n, da);
    const int n_edges = static_cast<int>(v.directions[def.contour].size());
    const int base = v.contour_first_plane[def.contour];
    const int next_plane = base + (def.edge + 1) % n_edges;         // contains ray b (alpha = 0)
    const int prev_plane = base + (def.edge + n_edges - 1) % n_edges;  // contains ray a (beta = 0)
    Clip(&W, Restrict(ch, ga, -Dot(ga, v.center), next_plane, pb.aux_base + 2 * cand.plane));
    if (W.empty()) return out;
    Clip(&W, Restrict(ch, gb, -Dot(gb, v.center), prev_plane, pb.aux_base + 2 * cand.plane + 1));
    if (W.empty()) return out;
  }
  for (const Line2& e : W.edges)
    if (e.label == -1) throw Error("exact hull: internal error (face not bounded by the box)");
  // Every other view's region lies inside the cone of its polygons' convex hull: clip W by it.
  // (A double-precision test with a wide margin skips the planes W lies clearly inside of.)
  std::vector<Eigen::Vector3d> w3;
  auto update_w3 = [&] {
    w3.clear();
    for (const Point2& p : W.vertices) w3.push_back(Lift(ch, Approx(p.x(), approx_tol), Approx(p.y(), approx_tol)));
  };
  update_w3();
  for (int j = 0; j < static_cast<int>(pb.views.size()); ++j) {
    if (j == cand.own_view) continue;
    const ViewData& v = pb.views[j];
    for (const auto& hp : v.hull) {
      // Only hull planes that are polygon edges clip W (see docs/exact-hull.md: clipping by the
      // other supporting planes of the convex hull left cracks in near-degenerate configurations).
      if (hp.label == kFake) continue;
      const Eigen::Vector3d nd = hp.da.cross(hp.db);
      bool clearly_inside = true;
      for (const Eigen::Vector3d& X : w3) {
        const Eigen::Vector3d r = X - v.center;
        if (!(nd.dot(r) > 1e-9 * nd.norm() * r.norm())) {
          clearly_inside = false;
          break;
        }
      }
      if (clearly_inside) continue;
      const std::array<FT, 3> n = Cross(hp.da, hp.db);
      const Line2 l = Restrict(ch, n, -Dot(n, v.center), hp.label, hp.label);
      if (CGAL::sign(l.a) == CGAL::ZERO && CGAL::sign(l.b) == CGAL::ZERO) {
        if (CGAL::sign(l.c) == CGAL::NEGATIVE) return out;
        continue;
      }
      Clip(&W, l);
      if (W.empty()) return out;
      update_w3();
    }
  }

  // Seeds: interior points of W; the first whose tests are reliable in every view is used.
  const int nv = static_cast<int>(pb.views.size());
  std::vector<Point2> seeds;
  {
    FT sx(0), sy(0);
    for (const Point2& p : W.vertices) {
      sx += p.x();
      sy += p.y();
    }
    const FT nw(static_cast<double>(W.vertices.size()));
    const Point2 c(sx / nw, sy / nw);
    seeds.push_back(c);
    for (std::size_t k = 0; k < W.vertices.size(); ++k)
      seeds.push_back(Point2((FT(3) * c.x() + W.vertices[k].x()) / FT(4), (FT(3) * c.y() + W.vertices[k].y()) / FT(4)));
  }
  std::vector<std::uint8_t> seed_inside(nv, 1);
  std::size_t seed_index = 0;
  auto test_seed = [&](std::size_t s) {
    const Eigen::Vector3d X = Lift(ch, Approx(seeds[s].x(), approx_tol), Approx(seeds[s].y(), approx_tol));
    for (int j = 0; j < nv; ++j) {
      if (j == cand.own_view) continue;
      bool reliable = true;
      seed_inside[j] = InsideView(pb.views[j], X, &reliable) ? 1 : 0;
      if (!reliable) return false;
    }
    return true;
  };
  while (seed_index < seeds.size() && !test_seed(seed_index)) ++seed_index;
  if (seed_index == seeds.size()) throw Error("exact hull: no reliable seed point on a face (degenerate input)");

  // Candidate segments of every other view.
  std::vector<std::vector<int>> per_view(nv);
  std::vector<int> stamp;
  std::vector<Eigen::Vector2d> projected;
  for (int j = 0; j < nv; ++j) {
    if (j == cand.own_view) continue;
    const ViewData& v = pb.views[j];
    projected.clear();
    bool in_front = true;
    for (const auto& X : w3) {
      const Eigen::Vector3d p = v.rotation * (X - v.center);
      if (!(p.z() > 1e-12)) in_front = false;
      projected.emplace_back(p.x() / p.z(), p.y() / p.z());
    }
    std::vector<int>& edges = per_view[j];
    if (in_front) {
      stamp.assign(v.edges.size(), 0);
      CullEdges(v, projected, &edges, &stamp, 1);
    } else {
      edges.resize(v.edges.size());
      for (std::size_t e = 0; e < v.edges.size(); ++e) edges[e] = static_cast<int>(e);
    }
    if (edges.empty() && !seed_inside[j]) return out;  // W lies outside view j entirely
  }

  // Exact segments, clipped to a rectangle around W.
  double wx0 = 1e300, wx1 = -1e300, wy0 = 1e300, wy1 = -1e300;
  for (const Point2& p : W.vertices) {
    const double x = Approx(p.x(), approx_tol), y = Approx(p.y(), approx_tol);
    wx0 = std::min(wx0, x);
    wx1 = std::max(wx1, x);
    wy0 = std::min(wy0, y);
    wy1 = std::max(wy1, y);
  }
  const double wsize = std::max({wx1 - wx0, wy1 - wy0, 1e-300});
  const double eps_len = 1e-8 * wsize;
  {
    const double m = 0.05 * wsize + 1e-9 * (1.0 + std::max({std::abs(wx0), std::abs(wx1), std::abs(wy0), std::abs(wy1)}));
    wx0 -= m;
    wx1 += m;
    wy0 -= m;
    wy1 += m;
  }
  const std::vector<Line2> outer{DoubleLine(0, 1, -wy0, 0), DoubleLine(-1, 0, wx1, 0), DoubleLine(0, -1, wy1, 0),
                                 DoubleLine(1, 0, -wx0, 0)};
  std::vector<Traits::Curve_2> curves;
  std::vector<char> view_has_segment(nv, 0);
  for (int j = 0; j < nv; ++j) {
    for (int e : per_view[j]) {
      if (pb.views[j].edge_on_hull[e]) continue;  // on W's boundary already
      SegTraits::X_monotone_curve_2 seg;
      const int pid = pb.views[j].edge_plane[e];
      if (!LiftSegment(pb, ch, outer, pid, eps_len, &seg)) continue;
      curves.emplace_back(seg, pid);
      view_has_segment[j] = 1;
    }
    if (j != cand.own_view && !view_has_segment[j] && !seed_inside[j]) return out;
  }
  out.segments = curves.size();
  if (curves.empty()) {
    // No other cone's boundary crosses W: W is entirely on the hull (every seed test inside).
    std::vector<int> ids;
    const std::size_t n = W.edges.size();
    for (std::size_t k = 0; k < n; ++k) {
      std::vector<int> key{pb.canonical[cand.plane]};
      for (int label : {W.edges[(k + n - 1) % n].label, W.edges[k].label})
        if (label >= 0) key.push_back(pb.canonical[label]);
      std::sort(key.begin(), key.end());
      key.erase(std::unique(key.begin(), key.end()), key.end());
      ids.push_back(static_cast<int>(out.keys.size()));
      out.keys.push_back(std::move(key));
      out.positions.push_back(LiftExact(ch, W.vertices[k]));
    }
    for (std::size_t k = 1; k + 1 < n; ++k) {
      std::array<int, 3> t{ids[0], ids[k], ids[k + 1]};
      if (!cand.outward_positive) std::swap(t[1], t[2]);
      out.triangles.push_back(t);
    }
    return out;
  }
  // W's edges as whole lines across the rectangle: W's corners become crossings (shared
  // endpoints would force exact evaluation of deep constructions in the sweep).
  // A W edge on polygon edge k of view j contains the rays of its vertices k and k+1 exactly;
  // where a lifted segment of the same chain (a concave neighbour) ends on such a ray, the line
  // is split there, so that the contact is a shared endpoint (one handle, "equal" by identity)
  // instead of a crossing the sweep would have to evaluate exactly. Same arrangement.
  for (const Line2& e : W.edges) {
    SegTraits::X_monotone_curve_2 seg;
    if (!ClipLineToRect(ch, e, outer, &seg)) continue;
    std::vector<Point2> splits;
    if (ch.direct() && e.label >= 0 && pb.planes[e.label].kind == PlaneKind::kCone) {
      const PlaneDef& ed = pb.planes[e.label];
      const int n_vertices = static_cast<int>(pb.views[ed.view].directions[ed.contour].size());
      for (int vertex : {ed.edge, (ed.edge + 1) % n_vertices}) {
        const auto it = ch.ray_points.find(std::array<int, 3>{ed.view, ed.contour, vertex});
        if (it != ch.ray_points.end()) splits.push_back(it->second);
      }
    }
    if (splits.empty()) {
      curves.emplace_back(seg, BoundaryCode(e.label));
      continue;
    }
    const auto compare_xy = K().compare_xy_2_object();
    const Point2& src = seg.source();
    const Point2& tgt = seg.target();
    const CGAL::Comparison_result dir = compare_xy(src, tgt);
    std::vector<Point2> chain{src};
    {
      std::vector<Point2> inner;
      for (const Point2& p : splits)
        if (compare_xy(src, p) == dir && compare_xy(p, tgt) == dir) inner.push_back(p);
      std::sort(inner.begin(), inner.end(), [&](const Point2& a, const Point2& b) { return compare_xy(a, b) == dir; });
      for (const Point2& p : inner)
        if (compare_xy(chain.back(), p) != CGAL::EQUAL) chain.push_back(p);
    }
    chain.push_back(tgt);
    for (std::size_t k = 0; k + 1 < chain.size(); ++k)
      curves.emplace_back(SegTraits::X_monotone_curve_2(seg.line(), chain[k], chain[k + 1]), BoundaryCode(e.label));
  }

  Arrangement arr;
  CGAL::insert(arr, curves.begin(), curves.end());

  // Locate a seed in a face (try the next reliable seed when it falls on an edge or vertex).
  Arrangement::Face_const_handle seed_face;
  bool located = false;
  CGAL::Arr_naive_point_location<Arrangement> locator(arr);
  for (; seed_index < seeds.size(); ++seed_index) {
    if (seed_index > 0 && !test_seed(seed_index)) continue;
    const auto result = locator.locate(seeds[seed_index]);
    if (const auto* f = boost::get<Arrangement::Face_const_handle>(&result)) {
      seed_face = *f;
      located = true;
      break;
    }
  }
  if (!located) throw Error("exact hull: seed point of a face lies on the arrangement (degenerate input)");

  // Parity of every view relative to the seed face, by a breadth-first walk that never crosses
  // W's boundary (edges whose data holds a negative code).
  std::vector<std::vector<std::uint8_t>> parity;
  std::vector<Arrangement::Face_const_handle> faces;
  std::unordered_map<const void*, int> face_index;
  auto index_of = [&](Arrangement::Face_const_handle f) {
    const auto it = face_index.find(&*f);
    return it == face_index.end() ? -1 : it->second;
  };
  auto view_of = [&](int data) { return IsBoundaryCode(data) ? -1 : pb.planes[data].view; };
  {
    std::vector<Arrangement::Face_const_handle> queue{seed_face};
    face_index[&*seed_face] = 0;
    faces.push_back(seed_face);
    parity.emplace_back(nv, 0);
    for (std::size_t qi = 0; qi < queue.size(); ++qi) {
      const auto F = queue[qi];
      const int fi = index_of(F);
      auto visit_ccb = [&](Arrangement::Ccb_halfedge_const_circulator start) {
        auto h = start;
        do {
          bool boundary = false;
          for (int d : h->curve().data()) boundary |= IsBoundaryCode(d);
          const auto G = h->twin()->face();
          if (!boundary && index_of(G) < 0) {
            std::vector<std::uint8_t> p = parity[fi];
            for (int d : h->curve().data()) {
              const int j = view_of(d);
              if (j >= 0) p[j] ^= 1;
            }
            face_index[&*G] = static_cast<int>(faces.size());
            faces.push_back(G);
            parity.push_back(std::move(p));
            queue.push_back(G);
          }
        } while (++h != start);
      };
      if (F->has_outer_ccb()) visit_ccb(F->outer_ccb());
      for (auto ic = F->inner_ccbs_begin(); ic != F->inner_ccbs_end(); ++ic) visit_ccb(*ic);
    }
  }
  std::vector<char> inside(faces.size(), 0);
  bool any_inside = false;
  for (std::size_t f = 0; f < faces.size(); ++f) {
    bool in = !faces[f]->is_unbounded();
    for (int j = 0; j < nv && in; ++j) {
      if (j == cand.own_view) continue;
      in = (seed_inside[j] ^ parity[f][j]) != 0;
    }
    inside[f] = in;
    any_inside |= in;
  }
  if (!any_inside) return out;

  // Boundary of the inside cells -> constrained triangulation -> triangles.
  std::map<const void*, int> local;  // arrangement vertex -> local index
  std::vector<Point2> cdt_points;    // per local index: the point the triangulation gets
  auto local_vertex = [&](Arrangement::Vertex_const_handle v) {
    const auto it = local.find(&*v);
    if (it != local.end()) return it->second;
    std::vector<int> key{pb.canonical[cand.plane]};
    std::vector<int> through;  // planes through the vertex besides the face's
    auto h = v->incident_halfedges();
    const auto start = h;
    do {
      for (int d : h->curve().data()) {
        const int plane_id = PlaneOfCode(d);
        if (plane_id < 0) continue;
        key.push_back(pb.canonical[plane_id]);
        if (plane_id != cand.plane && std::find(through.begin(), through.end(), plane_id) == through.end())
          through.push_back(plane_id);
      }
    } while (++h != start);
    std::sort(key.begin(), key.end());
    key.erase(std::unique(key.begin(), key.end()), key.end());
    const int id = static_cast<int>(out.keys.size());
    out.keys.push_back(std::move(key));
    Eigen::Vector3d X;
    EK::Point_2 exact_point;
    if (ch.direct() && LiftByPlanes(ch, through, &X, &exact_point)) {
      // The triangulation gets the point with its exact value already known (collinear
      // constraint vertices along W's edges and the segments make its orientation tests exact;
      // the arrangement's own point would be a sweep crossing, evaluated exactly in mpq).
      cdt_points.push_back(Point2(Point2::Rep(exact_point)));
    } else {
      X = LiftExact(ch, v->point());
      cdt_points.push_back(v->point());
    }
    out.positions.push_back(X);
    local.emplace(&*v, id);
    return id;
  };
  CDT cdt;
  std::map<int, CDT::Vertex_handle> cdt_vertex;
  auto cdt_handle = [&](Arrangement::Vertex_const_handle v) {
    const int id = local_vertex(v);
    auto it = cdt_vertex.find(id);
    if (it != cdt_vertex.end()) return it->second;
    CDT::Vertex_handle vh = cdt.insert(cdt_points[id]);
    vh->info() = id;
    cdt_vertex.emplace(id, vh);
    return vh;
  };
  for (std::size_t f = 0; f < faces.size(); ++f) {
    if (!inside[f]) continue;
    auto add_ccb = [&](Arrangement::Ccb_halfedge_const_circulator start) {
      auto h = start;
      do {
        const int g = index_of(h->twin()->face());
        if (g < 0 || !inside[g]) cdt.insert_constraint(cdt_handle(h->source()), cdt_handle(h->target()));
      } while (++h != start);
    };
    if (faces[f]->has_outer_ccb()) add_ccb(faces[f]->outer_ccb());
    for (auto ic = faces[f]->inner_ccbs_begin(); ic != faces[f]->inner_ccbs_end(); ++ic) add_ccb(*ic);
  }
  hull_detail::MarkDomains(cdt);
  for (auto fh = cdt.finite_faces_begin(); fh != cdt.finite_faces_end(); ++fh) {
    if (fh->info().nesting % 2 != 1) continue;
    std::array<int, 3> t{fh->vertex(0)->info(), fh->vertex(1)->info(), fh->vertex(2)->info()};
    if (!cand.outward_positive) std::swap(t[1], t[2]);
    out.triangles.push_back(t);
  }
  return out;
}

// Convex hull (counter-clockwise) of the given polygon vertices by gift wrapping, with the
// exact orientation of the ray directions (the same doubles that define the cone planes), so
// that no polygon vertex lies outside a hull plane. Returns false when it cannot be verified.
struct HullVertex {
  int contour, index;
  Eigen::Vector2d q;
  Eigen::Vector3d d;
};

bool ConvexHullOfRays(const std::vector<HullVertex>& pts, std::vector<int>* hull) {
  using EK = CGAL::Exact_predicates_inexact_constructions_kernel;
  hull->clear();
  const int n = static_cast<int>(pts.size());
  if (n < 3) return false;
  auto orient = [&](int a, int b, int c) {
    const EK::Vector_3 u(pts[a].d.x(), pts[a].d.y(), pts[a].d.z());
    const EK::Vector_3 v(pts[b].d.x(), pts[b].d.y(), pts[b].d.z());
    const EK::Vector_3 w(pts[c].d.x(), pts[c].d.y(), pts[c].d.z());
    return CGAL::orientation(u, v, w);
  };
  int start = 0;
  for (int i = 1; i < n; ++i)
    if (pts[i].q.x() < pts[start].q.x() || (pts[i].q.x() == pts[start].q.x() && pts[i].q.y() < pts[start].q.y())) start = i;
  int p = start;
  do {
    hull->push_back(p);
    int q = p == 0 ? 1 : 0;
    for (int r = 0; r < n; ++r) {
      if (r == p || pts[r].d == pts[p].d) continue;
      if (pts[q].d == pts[p].d) {
        q = r;
        continue;
      }
      const CGAL::Orientation o = orient(p, q, r);
      // On a collinear tie take the nearer point ahead: hull edges then follow the polygon's
      // own vertices along straight runs (pixel lattices make exact collinearity common), so
      // a hull plane that is a polygon edge's plane carries that edge's label.
      if (o == CGAL::CLOCKWISE ||
          (o == CGAL::COLLINEAR && (pts[r].q - pts[p].q).dot(pts[q].q - pts[p].q) > 0.0 &&
           (pts[r].q - pts[p].q).squaredNorm() < (pts[q].q - pts[p].q).squaredNorm()))
        q = r;
    }
    p = q;
    if (static_cast<int>(hull->size()) > n) return false;
  } while (p != start);
  if (hull->size() < 3) return false;
  // Verify: every vertex on the left of (or on) every hull edge.
  for (std::size_t k = 0; k < hull->size(); ++k) {
    const int a = (*hull)[k], b = (*hull)[(k + 1) % hull->size()];
    for (int r = 0; r < n; ++r)
      if (orient(a, b, r) == CGAL::CLOCKWISE) return false;
  }
  return true;
}

Problem BuildProblem(const std::vector<ViewPolygons>& views, const AxisBox& box) {
  Problem pb;
  pb.box = box;
  for (std::size_t i = 0; i < views.size(); ++i) {
    const ViewPolygons& vp = views[i];
    ViewData v;
    v.center = vp.camera.Center();
    v.rotation = vp.camera.cam_from_world.RotationMatrix();
    v.axis = v.rotation.row(2).transpose();
    v.inverted = vp.inverted;
    const CameraIntrinsics& k = vp.camera.intrinsics;
    for (const HullPolygon& poly : vp.polygons) {
      std::vector<Eigen::Vector2d> nrm;
      std::vector<Eigen::Vector3d> dir;
      for (const Eigen::Vector2d& px : poly.points) {
        const Eigen::Vector2d q((px.x() - k.cx) / k.fx, (px.y() - k.cy) / k.fy);
        nrm.push_back(q);
        dir.push_back(v.rotation.transpose() * Eigen::Vector3d(q.x(), q.y(), 1.0));
      }
      v.contour_first_plane.push_back(static_cast<int>(pb.planes.size()));
      for (std::size_t e = 0; e < nrm.size(); ++e) {
        PlaneDef def;
        def.kind = PlaneKind::kCone;
        def.view = static_cast<int>(i);
        def.contour = static_cast<int>(v.normalized.size());
        def.edge = static_cast<int>(e);
        v.edges.push_back({nrm[e], nrm[(e + 1) % nrm.size()]});
        v.edge_plane.push_back(static_cast<int>(pb.planes.size()));
        pb.planes.push_back(def);
      }
      v.normalized.push_back(std::move(nrm));
      v.directions.push_back(std::move(dir));
    }
    // Culling grid over the edges.
    Eigen::Vector2d lo(0, 0), hi(1, 1);
    if (!v.edges.empty()) {
      lo = hi = v.edges[0][0];
      for (const auto& e : v.edges)
        for (const auto& p : e) {
          lo = lo.cwiseMin(p);
          hi = hi.cwiseMax(p);
        }
    }
    v.grid_n = std::clamp(static_cast<int>(std::sqrt(static_cast<double>(v.edges.size()))), 1, 64);
    v.grid_min = lo;
    v.grid_cell = ((hi - lo) / v.grid_n).cwiseMax(Eigen::Vector2d::Constant(1e-12));
    v.grid.assign(v.grid_n * v.grid_n, {});
    for (std::size_t e = 0; e < v.edges.size(); ++e) {
      const Eigen::Vector2d a = v.edges[e][0].cwiseMin(v.edges[e][1]);
      const Eigen::Vector2d b = v.edges[e][0].cwiseMax(v.edges[e][1]);
      auto cell = [&](double c, int axis) {
        return std::clamp(static_cast<int>(std::floor((c - v.grid_min[axis]) / v.grid_cell[axis])), 0, v.grid_n - 1);
      };
      for (int gy = cell(a.y(), 1); gy <= cell(b.y(), 1); ++gy)
        for (int gx = cell(a.x(), 0); gx <= cell(b.x(), 0); ++gx) v.grid[gy * v.grid_n + gx].push_back(static_cast<int>(e));
    }
    v.near_depth = hull_detail::NearDepth(vp.camera, box, &v.near_cuts);
    // Convex hull planes. Inverted regions (outside the image counts as inside) are bounded by
    // the hull of their holes (the object's outlines) only where the box projects into the image.
    v.edge_on_hull.assign(v.edges.size(), 0);
    {
      v.cut_by_frustum = hull_detail::CutByFrustum(vp, box);
      v.frustum = hull_detail::FrustumCornerDirections(vp.camera);
      const bool use = !vp.inverted || v.cut_by_frustum;
      std::vector<HullVertex> pts;
      if (use)
        for (std::size_t c = 0; c < vp.polygons.size(); ++c) {
          if (vp.inverted && !vp.polygons[c].is_hole) continue;
          for (std::size_t i = 0; i < v.normalized[c].size(); ++i)
            pts.push_back({static_cast<int>(c), static_cast<int>(i), v.normalized[c][i], v.directions[c][i]});
        }
      std::vector<int> hull;
      if (use && ConvexHullOfRays(pts, &hull)) {
        for (std::size_t h = 0; h < hull.size(); ++h) {
          const HullVertex& a = pts[hull[h]];
          const HullVertex& b = pts[hull[(h + 1) % hull.size()]];
          int label = kFake;
          if (a.contour == b.contour) {
            const int nc = static_cast<int>(v.normalized[a.contour].size());
            int edge = -1;
            if (b.index == (a.index + 1) % nc) edge = a.index;
            else if (a.index == (b.index + 1) % nc) edge = b.index;
            if (edge >= 0) {
              const int local = v.contour_first_plane[a.contour] - v.contour_first_plane[0] + edge;
              label = v.edge_plane[local];
              v.edge_on_hull[local] = 1;
            }
          }
          v.hull.push_back({a.d, b.d, label});
        }
      }
    }
    pb.views.push_back(std::move(v));
  }
  for (int axis = 0; axis < 3; ++axis)
    for (int upper = 0; upper < 2; ++upper) {
      PlaneDef def;
      def.kind = PlaneKind::kBox;
      def.box_axis = axis;
      def.box_upper = upper != 0;
      pb.bounding_planes.push_back(static_cast<int>(pb.planes.size()));
      pb.planes.push_back(def);
    }
  pb.canonical.resize(pb.planes.size());
  for (std::size_t id = 0; id < pb.planes.size(); ++id) pb.canonical[id] = static_cast<int>(id);
  {
    using EK = CGAL::Exact_predicates_inexact_constructions_kernel;
    auto vec = [](const Eigen::Vector3d& d) { return EK::Vector_3(d.x(), d.y(), d.z()); };
    for (const ViewData& v : pb.views) {
      const std::size_t ne = v.edge_plane.size();
      std::vector<Eigen::Vector3d> na(ne);
      std::vector<std::array<const Eigen::Vector3d*, 2>> ends(ne);
      for (std::size_t e = 0; e < ne; ++e) {
        const PlaneDef& def = pb.planes[v.edge_plane[e]];
        ends[e] = {&DirectionAt(v, def.contour, def.edge), &DirectionAt(v, def.contour, def.edge + 1)};
        na[e] = ends[e][0]->cross(*ends[e][1]).normalized();
      }
      for (std::size_t a = 0; a < ne; ++a)
        for (std::size_t b = a + 1; b < ne; ++b) {
          if (pb.canonical[v.edge_plane[b]] != v.edge_plane[b]) continue;
          if (std::abs(na[a].dot(na[b])) < 1.0 - 1e-12) continue;  // clearly different planes
          const EK::Vector_3 pa = vec(*ends[a][0]), pb2 = vec(*ends[a][1]);
          if (CGAL::orientation(pa, pb2, vec(*ends[b][0])) == CGAL::COLLINEAR &&
              CGAL::orientation(pa, pb2, vec(*ends[b][1])) == CGAL::COLLINEAR)
            pb.canonical[v.edge_plane[b]] = pb.canonical[v.edge_plane[a]];
        }
    }
  }
  for (std::size_t i = 0; i < pb.views.size(); ++i) {
    if (!pb.views[i].cut_by_frustum) continue;
    for (int corner = 0; corner < 4; ++corner) {
      PlaneDef def;
      def.kind = PlaneKind::kFrustum;
      def.view = static_cast<int>(i);
      def.box_axis = corner;
      pb.bounding_planes.push_back(static_cast<int>(pb.planes.size()));
      pb.planes.push_back(def);
    }
  }
  for (std::size_t i = 0; i < pb.views.size(); ++i) {
    if (!pb.views[i].near_cuts) continue;
    PlaneDef def;
    def.kind = PlaneKind::kNear;
    def.view = static_cast<int>(i);
    pb.views[i].near_plane = static_cast<int>(pb.planes.size());
    pb.bounding_planes.push_back(static_cast<int>(pb.planes.size()));
    pb.planes.push_back(def);
  }
  for (std::size_t id = pb.canonical.size(); id < pb.planes.size(); ++id) pb.canonical.push_back(static_cast<int>(id));
  // Exact plane coefficients, the same expressions as MakeExactPlane and LiftSegment's wedge.
  {
    auto z3 = [](const Eigen::Vector3d& a) { return std::array<Zf, 3>{Zf(a.x()), Zf(a.y()), Zf(a.z())}; };
    auto cross = [](const std::array<Zf, 3>& a, const std::array<Zf, 3>& b) {
      return std::array<Zf, 3>{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    };
    auto dot = [](const std::array<Zf, 3>& a, const std::array<Zf, 3>& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
    const int np = static_cast<int>(pb.planes.size());
    pb.aux_base = np;
    pb.zplanes.resize(3 * static_cast<std::size_t>(np));
    pb.dplanes.resize(static_cast<std::size_t>(np));
    for (int id = 0; id < np; ++id) {
      const PlaneDef& def = pb.planes[id];
      Problem::ZPlane& z = pb.zplanes[id];
      if (def.kind == PlaneKind::kCone) {
        const ViewData& v = pb.views[def.view];
        const auto da = z3(DirectionAt(v, def.contour, def.edge)), db = z3(DirectionAt(v, def.contour, def.edge + 1));
        const auto c = z3(v.center);
        z.n = cross(da, db);
        z.h0 = -dot(z.n, c);
        Problem::ZPlane& wa = pb.zplanes[np + 2 * id];
        Problem::ZPlane& wb = pb.zplanes[np + 2 * id + 1];
        wa.n = cross(db, z.n);  // (X - C).ga = alpha |n|^2
        wa.h0 = -dot(wa.n, c);
        wb.n = cross(z.n, da);  // (X - C).gb = beta |n|^2
        wb.h0 = -dot(wb.n, c);
      } else if (def.kind == PlaneKind::kBox) {
        z.n = {Zf(0.0), Zf(0.0), Zf(0.0)};
        z.n[def.box_axis] = Zf(def.box_upper ? 1.0 : -1.0);
        z.h0 = Zf(def.box_upper ? -pb.box.max[def.box_axis] : pb.box.min[def.box_axis]);
      } else if (def.kind == PlaneKind::kFrustum) {
        const ViewData& v = pb.views[def.view];
        const auto m = cross(z3(v.frustum[def.box_axis]), z3(v.frustum[(def.box_axis + 1) % 4]));
        z.n = {-m[0], -m[1], -m[2]};
        z.h0 = dot(m, z3(v.center));
      } else {
        const ViewData& v = pb.views[def.view];
        const auto a = z3(v.axis);
        z.n = {-a[0], -a[1], -a[2]};
        z.h0 = dot(a, z3(v.center)) + Zf(v.near_depth);
      }
      pb.dplanes[id] = {z.n[0].to_double(), z.n[1].to_double(), z.n[2].to_double(), z.h0.to_double()};
    }
  }
  return pb;
}

}  // namespace

TriangleMesh ComputeExactVisualHullFaces(const std::vector<ViewPolygons>& views, const AxisBox& box,
                                         int num_threads, ExactHullSummary* summary) {
  ExactHullOptions options;
  options.num_threads = num_threads;
  return ComputeExactVisualHullFaces(views, box, options, summary);
}

TriangleMesh ComputeExactVisualHullFaces(const std::vector<ViewPolygons>& views, const AxisBox& box,
                                         const ExactHullOptions& options, ExactHullSummary* summary) {
  const Stopwatch watch;
  ExactHullSummary& s = *summary;
  const int num_threads = options.num_threads;
  Problem pb = BuildProblem(views, box);
  pb.direct_points = options.direct_exact_points;
  std::vector<Candidate> candidates;
  for (int id = 0; id < static_cast<int>(pb.planes.size()); ++id) {
    const PlaneDef& def = pb.planes[id];
    Candidate c;
    c.plane = id;
    if (def.kind == PlaneKind::kCone) {
      c.own_view = def.view;
      c.outward_positive = pb.views[def.view].inverted;  // region side is +n (normal) unless inverted
    } else {
      c.outward_positive = true;
    }
    candidates.push_back(c);
  }
  s.cone_faces = candidates.size();
  std::vector<FaceOutput> outputs(candidates.size());
  auto run = [&](std::size_t begin, std::size_t end) {
    for (std::size_t c = begin; c < end; ++c) outputs[c] = ProcessFace(pb, candidates[c]);
  };
  if (num_threads == 1) {
    run(0, candidates.size());
  } else {
    const int threads = num_threads > 0 ? num_threads : static_cast<int>(tbb::this_task_arena::max_concurrency());
    tbb::global_control control(tbb::global_control::max_allowed_parallelism, threads);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, candidates.size(), 8),
                      [&](const tbb::blocked_range<std::size_t>& r) { run(r.begin(), r.end()); });
  }
  // Stitch by exact vertex coordinates (see LiftExact; `keys` only count local vertices).
  TriangleMesh mesh;
  // Vertices are identified by their exact coordinates (rounded once, see LiftExact): the set
  // of planes through a vertex read from one face's arrangement is not enough where more than
  // three planes meet (symmetric views), since faces may see different subsets of them.
  std::map<std::array<double, 3>, int> global;
  for (const FaceOutput& fo : outputs) {
    s.segments += fo.segments;
    if (fo.triangles.empty()) continue;
    ++s.faces_on_hull;
    std::vector<int> ids(fo.keys.size());
    for (std::size_t k = 0; k < fo.keys.size(); ++k) {
      const Eigen::Vector3d& X = fo.positions[k];
      const auto [it, inserted] = global.emplace(std::array<double, 3>{X.x(), X.y(), X.z()}, static_cast<int>(mesh.vertices.size()));
      if (inserted) mesh.vertices.push_back(X);
      ids[k] = it->second;
    }
    for (const auto& t : fo.triangles) {
      const std::array<int, 3> g{ids[t[0]], ids[t[1]], ids[t[2]]};
      if (g[0] == g[1] || g[1] == g[2] || g[0] == g[2]) continue;
      mesh.faces.push_back(g);
    }
  }
  s.time_ms = watch.ElapsedMs();
  hull_detail::FillSummaryFromMesh(mesh, &s);
  return mesh;
}

}  // namespace fvg
