// Exact visual hull, per-face algorithm (see exact_hull.h and docs/exact-hull.md).
// The only translation unit with CGAL's 2D arrangement and constrained triangulation.
#include <CGAL/Arr_consolidated_curve_data_traits_2.h>
#include <CGAL/Arr_naive_point_location.h>
#include <CGAL/Arr_segment_traits_2.h>
#include <CGAL/Arrangement_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <climits>
#include <cstdint>
#include <array>
#include <cmath>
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
using SegTraits = CGAL::Arr_segment_traits_2<K>;
using Traits = CGAL::Arr_consolidated_curve_data_traits_2<SegTraits, int>;
using Arrangement = CGAL::Arrangement_2<Traits>;

using CDT = hull_detail::NestingCdt<K>;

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
};

// Exact plane n.X + h0 = 0, outward normal n: the solid side is n.X + h0 <= 0 for box / near
// planes; for cone planes n = d_a x d_b and the cone's region side is n.(X - C) > 0.
struct ExactPlane {
  std::array<FT, 3> n;
  FT h0;
};

// Double approximation without forcing exact evaluation (CGAL::to_double may compute exactly).
double Approx(const FT& x) {
  const std::pair<double, double> i = CGAL::to_interval(x);
  return 0.5 * (i.first + i.second);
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
};

Chart MakeChart(const ExactPlane& plane) {
  Chart c;
  c.plane = plane;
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
  const auto& n = c.plane.n;
  const FT z = -(n[c.a0] * p.x() + n[c.a1] * p.y() + c.plane.h0) / n[c.drop];
  Eigen::Vector3d X;
  X[c.a0] = CGAL::to_double(p.x().exact());
  X[c.a1] = CGAL::to_double(p.y().exact());
  X[c.drop] = CGAL::to_double(z.exact());
  return X;
}

Eigen::Vector3d Lift(const Chart& c, double x, double y) {
  Eigen::Vector3d X;
  X[c.a0] = x;
  X[c.a1] = y;
  X[c.drop] = -(c.n_dbl[c.a0] * x + c.n_dbl[c.a1] * y + c.h0_dbl) / c.n_dbl[c.drop];
  return X;
}

// Line a x + b y + c = 0 in a chart; "inside" is a x + b y + c >= 0; direction (b, -a).
struct Line2 {
  FT a, b, c;
  int label = -1;  // plane id
};

// Restriction of the 3D affine function m.X + m0 to the chart, scaled by |n[drop]| > 0.
Line2 Restrict(const Chart& ch, const std::array<FT, 3>& m, const FT& m0, int label) {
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

CGAL::Sign SideOf(const Line2& l, const Point2& p) { return CGAL::sign(l.a * p.x() + l.b * p.y() + l.c); }

// Convex polygon as its edge lines in counter-clockwise order; vertex k = edge(k-1) x edge(k).
struct ConvexPolygon {
  std::vector<Line2> edges;
  std::vector<Point2> vertices;
  void UpdateVertices() {
    vertices.clear();
    const std::size_t n = edges.size();
    for (std::size_t k = 0; k < n; ++k) vertices.push_back(Intersect(edges[(k + n - 1) % n], edges[k]));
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
    s[k] = SideOf(clip, poly->vertices[k]);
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
  // Walk from vertex `next` around to vertex `prev`, keeping the edges that start at kept vertices.
  // Edge k runs from vertex k to k+1. Kept: edge `last` (from the negative vertex `last` to `next`,
  // truncated) unless `next` lies on the clip line, edges next .. prev-1, and edge prev (to the
  // negative vertex `first`, truncated) unless `prev` lies on the clip line.
  if (s[next] != CGAL::ZERO) out.push_back(poly->edges[last]);
  for (std::size_t k = next; k != prev; k = (k + 1) % n) out.push_back(poly->edges[k]);
  if (s[prev] != CGAL::ZERO) out.push_back(poly->edges[prev]);
  out.push_back(clip);
  poly->edges = std::move(out);
  if (poly->edges.size() < 3) {
    poly->edges.clear();
    poly->vertices.clear();
    return;
  }
  poly->UpdateVertices();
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
                 Segment2* seg) {
  const PlaneDef& def = pb.planes[plane];
  const ViewData& v = pb.views[def.view];
  const ExactPlane ep = MakeExactPlane(pb, plane);
  const Line2 L = Restrict(ch, ep.n, ep.h0, plane);
  if (CGAL::sign(L.a) == CGAL::ZERO && CGAL::sign(L.b) == CGAL::ZERO) return false;  // parallel planes
  // Wedge: X - C = alpha d_a + beta d_b with alpha, beta >= 0.
  const Eigen::Vector3d& da = DirectionAt(v, def.contour, def.edge);
  const Eigen::Vector3d& db = DirectionAt(v, def.contour, def.edge + 1);
  const std::array<FT, 3> ga = Cross(db, ep.n);  // (X-C).ga = alpha |n|^2
  const std::array<FT, 3> gb = Cross(ep.n, da);  // (X-C).gb = beta |n|^2
  std::vector<Line2> constraints = outer;
  constraints.push_back(Restrict(ch, ga, -Dot(ga, v.center), 1));  // label 1: wedge bound
  constraints.push_back(Restrict(ch, gb, -Dot(gb, v.center), 1));
  const FT vx = L.b, vy = -L.a;  // direction of L
  bool have_lo = false, have_hi = false, lo_wedge = false, hi_wedge = false;
  Point2 lo, hi;
  FT lo_t, hi_t;
  for (const Line2& g : constraints) {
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
      }
    } else {
      if (!have_hi || t < hi_t) {
        hi = q;
        hi_t = t;
        have_hi = true;
        hi_wedge = g.label == 1;
      }
    }
  }
  if (!have_lo || !have_hi || !(lo_t < hi_t)) return false;
  (void)eps_len;
  (void)lo_wedge;
  (void)hi_wedge;
  *seg = Segment2(lo, hi);
  return true;
}

bool ClipLineToRect(const Line2& L, const std::vector<Line2>& outer, Segment2* seg) {
  const FT vx = L.b, vy = -L.a;
  bool have_lo = false, have_hi = false;
  Point2 lo, hi;
  FT lo_t, hi_t;
  for (const Line2& g : outer) {
    const FT den = g.a * vx + g.b * vy;
    const CGAL::Sign sd = CGAL::sign(den);
    if (sd == CGAL::ZERO) continue;  // parallel to a rectangle side (the other pair bounds it)
    const Point2 q = Intersect(L, g);
    const FT t = q.x() * vx + q.y() * vy;
    if (sd == CGAL::POSITIVE) {
      if (!have_lo || t > lo_t) { lo = q; lo_t = t; have_lo = true; }
    } else {
      if (!have_hi || t < hi_t) { hi = q; hi_t = t; have_hi = true; }
    }
  }
  if (!have_lo || !have_hi || !(lo_t < hi_t)) return false;
  *seg = Segment2(lo, hi);
  return true;
}

FaceOutput ProcessFace(const Problem& pb, const Candidate& cand) {
  FaceOutput out;
  const ExactPlane plane = MakeExactPlane(pb, cand.plane);
  const Chart ch = MakeChart(plane);
  const PlaneDef& def = pb.planes[cand.plane];

  // W: the chart rectangle of the box, clipped by the bounding planes and the face's wedge.
  ConvexPolygon W;
  {
    const double x0 = pb.box.min[ch.a0], x1 = pb.box.max[ch.a0];
    const double y0 = pb.box.min[ch.a1], y1 = pb.box.max[ch.a1];
    const double mx = 0.5 * (x1 - x0) + 1.0, my = 0.5 * (y1 - y0) + 1.0;
    const double X0 = x0 - mx, X1 = x1 + mx, Y0 = y0 - my, Y1 = y1 + my;
    W.edges = {Line2{FT(0), FT(1), FT(-Y0), -1}, Line2{FT(-1), FT(0), FT(X1), -1},
               Line2{FT(0), FT(-1), FT(Y1), -1}, Line2{FT(1), FT(0), FT(-X0), -1}};
    W.UpdateVertices();
  }
  for (int bp : pb.bounding_planes) {
    if (bp == cand.plane) continue;
    const ExactPlane e = MakeExactPlane(pb, bp);
    Line2 l = Negated(Restrict(ch, e.n, e.h0, bp));  // keep n.X + h0 <= 0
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
    Clip(&W, Restrict(ch, ga, -Dot(ga, v.center), next_plane));
    if (W.empty()) return out;
    Clip(&W, Restrict(ch, gb, -Dot(gb, v.center), prev_plane));
    if (W.empty()) return out;
  }
  for (const Line2& e : W.edges)
    if (e.label == -1) throw Error("exact hull: internal error (face not bounded by the box)");
  // Every other view's region lies inside the cone of its polygons' convex hull: clip W by it.
  // (A double-precision test with a wide margin skips the planes W lies clearly inside of.)
  std::vector<Eigen::Vector3d> w3;
  auto update_w3 = [&] {
    w3.clear();
    for (const Point2& p : W.vertices) w3.push_back(Lift(ch, Approx(p.x()), Approx(p.y())));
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
      const Line2 l = Restrict(ch, n, -Dot(n, v.center), hp.label);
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
    const Eigen::Vector3d X = Lift(ch, Approx(seeds[s].x()), Approx(seeds[s].y()));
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
    const double x = Approx(p.x()), y = Approx(p.y());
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
  const std::vector<Line2> outer{Line2{FT(0), FT(1), FT(-wy0), 0}, Line2{FT(-1), FT(0), FT(wx1), 0},
                                 Line2{FT(0), FT(-1), FT(wy1), 0}, Line2{FT(1), FT(0), FT(-wx0), 0}};
  std::vector<Traits::Curve_2> curves;
  std::vector<char> view_has_segment(nv, 0);
  for (int j = 0; j < nv; ++j) {
    for (int e : per_view[j]) {
      if (pb.views[j].edge_on_hull[e]) continue;  // on W's boundary already
      Segment2 seg;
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
  for (const Line2& e : W.edges) {
    Segment2 seg;
    if (ClipLineToRect(e, outer, &seg)) curves.emplace_back(seg, BoundaryCode(e.label));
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
  auto local_vertex = [&](Arrangement::Vertex_const_handle v) {
    const auto it = local.find(&*v);
    if (it != local.end()) return it->second;
    std::vector<int> key{pb.canonical[cand.plane]};
    auto h = v->incident_halfedges();
    const auto start = h;
    do {
      for (int d : h->curve().data()) {
        const int plane_id = PlaneOfCode(d);
        if (plane_id >= 0) key.push_back(pb.canonical[plane_id]);
      }
    } while (++h != start);
    std::sort(key.begin(), key.end());
    key.erase(std::unique(key.begin(), key.end()), key.end());
    const int id = static_cast<int>(out.keys.size());
    out.keys.push_back(std::move(key));
    out.positions.push_back(LiftExact(ch, v->point()));
    local.emplace(&*v, id);
    return id;
  };
  CDT cdt;
  std::map<int, CDT::Vertex_handle> cdt_vertex;
  auto cdt_handle = [&](Arrangement::Vertex_const_handle v) {
    const int id = local_vertex(v);
    auto it = cdt_vertex.find(id);
    if (it != cdt_vertex.end()) return it->second;
    CDT::Vertex_handle vh = cdt.insert(v->point());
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
  return pb;
}

}  // namespace

TriangleMesh ComputeExactVisualHullFaces(const std::vector<ViewPolygons>& views, const AxisBox& box,
                                         int num_threads, ExactHullSummary* summary) {
  const Stopwatch watch;
  ExactHullSummary& s = *summary;
  const Problem pb = BuildProblem(views, box);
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
