// Exact visual hull, viewing-edge algorithm (ExactHullAlgorithm::kViewingEdges; see exact_hull.h
// and docs/exact-hull.md): viewing edges -> traced edges and triple points -> face cycles, every
// decision a filtered exact sign of plane determinants (plane_predicates.h), every vertex named
// by the three planes it lies on.
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <map>
#include <stdexcept>
#include <unordered_map>

#include "face_triangulation.h"
#include "fvg/core/error.h"
#include "fvg/core/progress.h"
#include "fvg/hull/exact_hull.h"
#include "plane_predicates.h"

namespace fvg {
namespace hull_detail {
namespace {

constexpr int kNone = -1;

// An invariant of the construction does not hold (a bug, not a user error): the run ends with
// status kFailed and this message.
struct Inconsistency : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// ---------------------------------------------------------------------------------------------
// The problem: planes, views, bounding region.

struct PlaneInfo {
  bool cone = false;
  int view = kNone;                 // cone, near, frustum: the camera
  int edge = kNone;                 // cone: view-local edge index (= index of its first vertex)
  int prev = kNone, next = kNone;   // cone: the faces before and after it in its contour
  std::int8_t sigma_prev = 0;       // cone: sign of f_prev on this face (convexity of its first vertex)
  std::int8_t sigma_next = 0;       // cone: sign of f_next on this face (convexity of its second vertex)
  std::int8_t inner = 0;            // sign of f on the solid's side (cone: region side)
};

// Per view: its polygon vertices (as world ray directions and normalized image coordinates),
// a grid over the image for candidate edges, and reference points of known status.
struct ViewInfo {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // cam_from_world
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  bool inverted = false;
  bool active = false;  // has cone faces (carves)
  std::vector<Eigen::Vector3d> dir;   // per vertex: world ray direction (the exact input)
  std::vector<Eigen::Vector2d> q;     // per vertex: normalized image coordinates (for the grid)
  std::vector<int> next_vertex, prev_vertex;
  std::vector<int> plane;             // per vertex e: plane id of the edge from e to next_vertex[e]
  // Grid (normalized coordinates), edges listed in every cell their inflated segment touches.
  Eigen::Vector2d grid_min = Eigen::Vector2d::Zero();
  double cell = 1.0;
  int nx = 1, ny = 1;
  Eigen::Vector2d box_min = Eigen::Vector2d::Zero(), box_max = Eigen::Vector2d::Zero();  // vertices + margin
  std::vector<int> cell_begin;          // CSR over cells
  std::vector<int> cell_edges;          // edge indices
  std::vector<std::int8_t> cell_side;   // per item: sign of f_edge at the cell's reference direction
  std::vector<Eigen::Vector3d> ref_dir; // per cell: a direction from the centre of known status
  std::vector<std::uint8_t> ref_inside;
  std::vector<int> order;               // other active views, most useful first (viewing edges)

  Eigen::Vector2d Project(const Eigen::Vector3d& x, double* depth = nullptr) const {
    const Eigen::Vector3d p = rotation * (x - center);
    if (depth) *depth = p.z();
    return Eigen::Vector2d(p.x() / p.z(), p.y() / p.z());
  }
  int CellX(double x) const { return std::clamp(static_cast<int>(std::floor((x - grid_min.x()) / cell)), 0, nx - 1); }
  int CellY(double y) const { return std::clamp(static_cast<int>(std::floor((y - grid_min.y()) / cell)), 0, ny - 1); }
  int NumEdges() const { return static_cast<int>(plane.size()); }
};

// A vertex of the bounding region B (box cut by near and frustum planes) and B's faces.
struct BoundVertex {
  std::array<int, 3> planes;  // sorted
  std::array<IA, 3> x;
};

struct Problem {
  PlaneSet planes;
  std::vector<PlaneInfo> info;
  std::vector<ViewInfo> views;
  std::vector<int> bounding;  // bounding plane ids
  AxisBox box;
  double scale = 1.0;         // largest |coordinate| of the box (tolerances)
  std::vector<BoundVertex> b_vertices;
  std::vector<std::array<int, 2>> b_edges;  // pairs of b_vertices
  bool b_empty = false;
};

// ---------------------------------------------------------------------------------------------
// Vertices named by planes.

std::uint64_t Key(std::array<int, 3> p) {
  std::sort(p.begin(), p.end());
  return (static_cast<std::uint64_t>(p[0]) << 42) | (static_cast<std::uint64_t>(p[1]) << 21) | static_cast<std::uint64_t>(p[2]);
}

// A point V(a, b, c) with enclosures of its coordinates and sign det3(a, b, c) (rows in this order).
struct VertexRef {
  int a = kNone, b = kNone, c = kNone;
  std::array<IA, 3> x;
  int det3 = 0;
};

Eigen::Vector3d Mid(const std::array<IA, 3>& x) {
  return Eigen::Vector3d(0.5 * (x[0].inf() + x[0].sup()), 0.5 * (x[1].inf() + x[1].sup()), 0.5 * (x[2].inf() + x[2].sup()));
}
double Radius(const std::array<IA, 3>& x) {
  double r = 0.0;
  for (const IA& v : x) r = std::max(r, 0.5 * (v.sup() - v.inf()));
  return r;
}

// ---------------------------------------------------------------------------------------------
// A line L(a, b) with a point on it: every plane is seen through F = f(anchor) and G = n.u
// (u = n_a x n_b). For planes g, p crossing L: F_p G_g - F_g G_p = det4(a, b, g, p) and
// G_g = det3(a, b, g), whatever the anchor, so all predicates on L are 2x2 interval
// determinants of cached values, with the exact det4 behind them.

struct LineFrame {
  int a = kNone, b = kNone;
  std::array<IA, 3> anchor;
  std::array<IA, 3> u;
  int anchor_plane = kNone;  // the anchor is V(a, b, anchor_plane) (kNone: an exact point, no vertex)
  int anchor_det3 = 0;       // sign det3(a, b, anchor_plane)
};

struct OnLine {
  int plane = kNone;
  IA F, G;
  int g_sign = 0;  // sign det3(a, b, plane): 0 = parallel to L
};

class Context {
 public:
  explicit Context(const Problem& pb) : pb_(pb) {
    stamps_.resize(pb.views.size());
    for (std::size_t j = 0; j < pb.views.size(); ++j) stamps_[j].assign(pb.views[j].NumEdges(), 0);
    cache_.resize(pb.planes.size());
    cache_stamp_.assign(pb.planes.size(), 0);
  }
  PredicateStats stats;

  // Eval with a cache that lives until the next NewLine().
  void NewLine() {
    if (++line_stamp_ == 0) {
      std::fill(cache_stamp_.begin(), cache_stamp_.end(), 0);
      line_stamp_ = 1;
    }
  }
  const OnLine& Cached(const LineFrame& L, int p) {
    if (cache_stamp_[p] != line_stamp_) {
      cache_[p] = Eval(L, p);
      cache_stamp_[p] = line_stamp_;
    }
    return cache_[p];
  }

  OnLine Eval(const LineFrame& L, int p) {
    const IntervalPlane& ip = pb_.planes.interval(p);
    OnLine o;
    o.plane = p;
    o.F = EvalPlane(ip, L.anchor);
    o.G = DotN(ip, L.u);
    o.g_sign = CertainSign(o.G);
    if (o.g_sign == 0) o.g_sign = ExactSignDet3(pb_.planes, L.a, L.b, p, &stats);
    return o;
  }
  // sign(t_g - t_h) along u (both cross L).
  int Order(const LineFrame& L, const OnLine& g, const OnLine& h) {
    if (g.plane == h.plane) return 0;
    int s = CertainSign(h.F * g.G - g.F * h.G);  // det4(a, b, g, h)
    if (s == 0) s = ExactSignDet4(pb_.planes, L.a, L.b, g.plane, h.plane, &stats);
    return s * g.g_sign * h.g_sign;
  }
  // sign f_p(V(a, b, g)) (g crosses L).
  int SideAtCrossing(const LineFrame& L, const OnLine& g, const OnLine& p) {
    int s = CertainSign(p.F * g.G - g.F * p.G);  // det4(a, b, g, p)
    if (s == 0) s = ExactSignDet4(pb_.planes, L.a, L.b, g.plane, p.plane, &stats);
    return s * g.g_sign;
  }
  // sign f_p(anchor) for an anchor that is a vertex.
  int SideAtAnchor(const LineFrame& L, const OnLine& p) {
    int s = CertainSign(p.F);
    if (s == 0) s = ExactSignDet4(pb_.planes, L.a, L.b, L.anchor_plane, p.plane, &stats) * L.anchor_det3;
    return s;
  }
  // Sign of f_p on L when p is parallel to L (constant along it): f_p at the crossing of L with
  // any plane that does cross it (`witness`), perturbed like every other decision.
  int SideOfParallel(const LineFrame& L, const OnLine& p, const OnLine& witness) { return SideAtCrossing(L, witness, p); }

  // sign f_p(X) for a vertex.
  int SideOfVertex(const VertexRef& X, int p, bool* degenerate = nullptr) {
    const int s = CertainSign(EvalPlane(pb_.planes.interval(p), X.x));
    if (s != 0) {
      if (degenerate) *degenerate = false;
      return s;
    }
    return ExactSignDet4(pb_.planes, X.a, X.b, X.c, p, &stats, degenerate) * X.det3;
  }

  // V(a, b, c) for a plane c crossing L, its coordinates from the line (anchor - F/G u): wider
  // enclosures than VertexCoordinates, enough for projections and filters.
  VertexRef MakeVertex(const LineFrame& L, const OnLine& c) {
    VertexRef v;
    v.a = L.a;
    v.b = L.b;
    v.c = c.plane;
    v.det3 = c.g_sign;
    const IA t = -c.F / c.G;
    for (int k = 0; k < 3; ++k) v.x[k] = L.anchor[k] + t * L.u[k];
    const double r = Radius(v.x);
    if (!std::isfinite(r) || r > 1e-9 * (1.0 + Mid(v.x).cwiseAbs().maxCoeff())) v.x = VertexCoordinates(pb_.planes, L.a, L.b, c.plane, &stats);
    return v;
  }

  // Edges of view j whose inflated segments may meet the segment from p0 to p1 (normalized
  // coordinates) inflated by `margin`; each edge once.
  void Gather(int j, Eigen::Vector2d p0, Eigen::Vector2d p1, double margin, std::vector<int>* out) {
    out->clear();
    BeginGather();
    GatherMore(j, p0, p1, margin, out);
  }
  // A new set of gathered edges: GatherMore appends those not gathered since.
  void BeginGather() {
    if (++stamp_value_ == 0) {
      for (auto& s : stamps_) std::fill(s.begin(), s.end(), 0);
      stamp_value_ = 1;
    }
  }
  void GatherMore(int j, Eigen::Vector2d p0, Eigen::Vector2d p1, double margin, std::vector<int>* out) {
    const ViewInfo& v = pb_.views[j];
    std::vector<std::uint32_t>& stamp = stamps_[j];
    // Clip to the grid's box (no edge outside it).
    const Eigen::Vector2d lo = v.box_min - Eigen::Vector2d::Constant(margin);
    const Eigen::Vector2d hi = v.box_max + Eigen::Vector2d::Constant(margin);
    if (!ClipSegment(lo, hi, &p0, &p1)) return;
    const double xmin = std::min(p0.x(), p1.x()), xmax = std::max(p0.x(), p1.x());
    const double dx = p1.x() - p0.x(), dy = p1.y() - p0.y();
    const int ix0 = v.CellX(xmin - margin), ix1 = v.CellX(xmax + margin);
    for (int ix = ix0; ix <= ix1; ++ix) {
      // The segment's y range over this column (widened by the margin on both axes).
      const double cx0 = std::max(v.grid_min.x() + ix * v.cell - margin, xmin);
      const double cx1 = std::min(v.grid_min.x() + (ix + 1) * v.cell + margin, xmax);
      double ya, yb;
      if (std::abs(dx) <= 1e-300 || cx0 > cx1) {
        ya = std::min(p0.y(), p1.y());
        yb = std::max(p0.y(), p1.y());
      } else {
        const double y0 = p0.y() + (cx0 - p0.x()) / dx * dy, y1 = p0.y() + (cx1 - p0.x()) / dx * dy;
        ya = std::min(y0, y1);
        yb = std::max(y0, y1);
      }
      const int iy0 = v.CellY(ya - margin), iy1 = v.CellY(yb + margin);
      for (int iy = iy0; iy <= iy1; ++iy) {
        const int c = iy * v.nx + ix;
        for (int k = v.cell_begin[c]; k < v.cell_begin[c + 1]; ++k) {
          const int e = v.cell_edges[k];
          if (stamp[e] == stamp_value_) continue;
          stamp[e] = stamp_value_;
          out->push_back(e);
        }
      }
    }
  }

  // Whether the perturbed vertex X lies inside the region of view j (X in front of camera j).
  bool InsideView(int j, const VertexRef& X);

 private:
  static bool ClipSegment(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, Eigen::Vector2d* p0, Eigen::Vector2d* p1) {
    double t0 = 0.0, t1 = 1.0;
    const Eigen::Vector2d d = *p1 - *p0;
    for (int k = 0; k < 2; ++k) {
      if (d[k] == 0.0) {
        if ((*p0)[k] < lo[k] || (*p0)[k] > hi[k]) return false;
        continue;
      }
      double ta = (lo[k] - (*p0)[k]) / d[k], tb = (hi[k] - (*p0)[k]) / d[k];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      if (t0 > t1) return false;
    }
    const Eigen::Vector2d a = *p0 + t0 * d, b = *p0 + t1 * d;
    *p0 = a;
    *p1 = b;
    return true;
  }
  // Sign of det(w, X - C_j, d) = f(X) for the plane through C_j with normal d x w; 0 when zero.
  int AuxSide(int j, const Eigen::Vector3d& d, const Eigen::Vector3d& w, const VertexRef& X) {
    PlaneSource src;
    src.kind = PlaneKind::kCone;
    src.a = d;
    src.b = w;
    src.c = pb_.views[j].center;
    const PlaneCoefficients<IA> p = src.Coefficients<IA>();
    const int s = CertainSign(p.n[0] * X.x[0] + p.n[1] * X.x[1] + p.n[2] * X.x[2] + p.h);
    if (s != 0) return s;
    return ExactSideOfExtraPlane(pb_.planes, X.a, X.b, X.c, src, &stats);
  }
  // Parity walk from the reference direction w (status `inside`) to X over the edges `edges`
  // (with f_edge(w) signs `ref_side`); false when some test is degenerate (w, X and a polygon
  // vertex aligned), *on_ray then the vertex X lies on (when it is on that vertex's ray).
  bool WalkFrom(int j, const Eigen::Vector3d& w, bool inside, const int* edges, const std::int8_t* ref_side, int n,
                const VertexRef& X, bool* result, int* on_ray);

  const Problem& pb_;
  std::vector<std::vector<std::uint32_t>> stamps_;
  std::uint32_t stamp_value_ = 0;
  std::vector<OnLine> cache_;
  std::vector<std::uint32_t> cache_stamp_;
  std::uint32_t line_stamp_ = 0;
};

// Conservative 2D test (normalized image coordinates of one view, `margin` for every rounding):
// false when the edge from qa to qb certainly does not meet the segment from p0 to p1.
inline bool MayCross(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& qa,
                     const Eigen::Vector2d& qb, double margin) {
  const Eigen::Vector2d d = p1 - p0;
  const double len2 = d.squaredNorm();
  if (!(len2 > 1e-24)) return true;
  const double len = std::sqrt(len2);
  const Eigen::Vector2d ea = qa - p0, eb = qb - p0;
  const double sa = (d.x() * ea.y() - d.y() * ea.x()) / len, sb = (d.x() * eb.y() - d.y() * eb.x()) / len;
  if ((sa > margin && sb > margin) || (sa < -margin && sb < -margin)) return false;
  const double ta = d.dot(ea) / len, tb = d.dot(eb) / len;
  if ((ta < -margin && tb < -margin) || (ta > len + margin && tb > len + margin)) return false;
  return true;
}

bool Context::WalkFrom(int j, const Eigen::Vector3d& w, bool inside, const int* edges, const std::int8_t* ref_side, int n,
                       const VertexRef& X, bool* result, int* on_ray) {
  const ViewInfo& v = pb_.views[j];
  *on_ray = kNone;
  for (int k = 0; k < n; ++k) {
    const int e = edges[k];
    const int g = v.plane[e];
    const int sx = SideOfVertex(X, g);
    if (sx == ref_side[k]) continue;
    const int va = e, vb = v.next_vertex[e];
    const int sa = AuxSide(j, v.dir[va], w, X), sb = AuxSide(j, v.dir[vb], w, X);
    if (sa == 0 || sb == 0) {
      // X, w and a polygon vertex are aligned in the image. If X is on that vertex's ray (f of
      // both faces at the vertex exactly 0), no other reference helps: the caller applies the
      // vertex rule.
      for (int vert : {sa == 0 ? va : vb}) {
        bool d1 = false, d2 = false;
        SideOfVertex(X, v.plane[v.prev_vertex[vert]], &d1);
        SideOfVertex(X, v.plane[vert], &d2);
        if (d1 && d2) *on_ray = vert;
      }
      return false;
    }
    if (sa != sb) inside = !inside;
  }
  *result = inside;
  return true;
}

bool Context::InsideView(int j, const VertexRef& X) {
  const ViewInfo& v = pb_.views[j];
  double depth = 0.0;
  const Eigen::Vector2d q = v.Project(Mid(X.x), &depth);
  if (!(depth > 0.0)) throw Inconsistency("hull vertex behind a camera (outside the near planes)");
  const double margin = 1e-7 * (1.0 + q.cwiseAbs().maxCoeff()) + 8.0 * Radius(X.x) / depth * (1.0 + q.cwiseAbs().maxCoeff());
  if ((q.array() < v.box_min.array() - margin).any() || (q.array() > v.box_max.array() + margin).any())
    return v.inverted;  // no polygon there
  const int c = v.CellY(q.y()) * v.nx + v.CellX(q.x());
  const int* edges = v.cell_edges.data() + v.cell_begin[c];
  const std::int8_t* sides = v.cell_side.data() + v.cell_begin[c];
  const int n = v.cell_begin[c + 1] - v.cell_begin[c];
  bool result = false;
  int on_ray = kNone;
  if (WalkFrom(j, v.ref_dir[c], v.ref_inside[c] != 0, edges, sides, n, X, &result, &on_ray)) return result;
  if (on_ray == kNone) {
    // Other references inside the cell: their status from the cell's reference (both generic).
    const Eigen::Vector3d& w0 = v.ref_dir[c];
    const Eigen::Vector2d centre = v.grid_min + v.cell * Eigen::Vector2d((c % v.nx) + 0.5, (c / v.nx) + 0.5);
    for (int attempt = 1; attempt <= 8 && on_ray == kNone; ++attempt) {
      const Eigen::Vector2d o = centre + v.cell * Eigen::Vector2d(0.31 * std::sin(2.1 * attempt), 0.29 * std::cos(3.7 * attempt));
      const Eigen::Vector3d w = v.rotation.transpose() * Eigen::Vector3d(o.x(), o.y(), 1.0);
      bool inside = v.ref_inside[c] != 0, generic = true;
      std::vector<std::int8_t> wsides(n);
      for (int k = 0; k < n && generic; ++k) {
        const int e = edges[k];
        const Eigen::Vector3d& da = v.dir[e];
        const Eigen::Vector3d& db = v.dir[v.next_vertex[e]];
        const int s1 = SignDet3(da, db, w);
        wsides[k] = static_cast<std::int8_t>(s1);
        if (s1 == 0) {
          generic = false;
          break;
        }
        if (s1 == sides[k]) continue;
        const int ta = SignDet3(w0, w, da), tb = SignDet3(w0, w, db);
        if (ta == 0 || tb == 0) generic = false;
        else if (ta != tb) inside = !inside;
      }
      if (!generic) continue;
      if (WalkFrom(j, w, inside, edges, wsides.data(), n, X, &result, &on_ray)) return result;
    }
  }
  if (on_ray == kNone) throw Inconsistency("no generic reference point for a point-in-silhouette test");
  // X on the ray of polygon vertex on_ray: the region near that vertex is given by its two faces.
  const int f_prev = v.plane[v.prev_vertex[on_ray]], f_next = v.plane[on_ray];
  const bool left_prev = SideOfVertex(X, f_prev) > 0, left_next = SideOfVertex(X, f_next) > 0;
  const bool convex = pb_.info[f_next].sigma_prev > 0;
  const bool in_polygon = convex ? (left_prev && left_next) : (left_prev || left_next);
  return in_polygon != v.inverted;
}

// ---------------------------------------------------------------------------------------------
// Building the problem.

void BuildGrid(ViewInfo* v) {
  const int ne = v->NumEdges();
  Eigen::Vector2d lo = v->q[0], hi = v->q[0];
  for (const Eigen::Vector2d& p : v->q) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double extent = std::max((hi - lo).maxCoeff(), 1e-9);
  const double margin = 1e-6 * (1.0 + std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff())) + 1e-6 * extent;
  v->box_min = lo - Eigen::Vector2d::Constant(margin);
  v->box_max = hi + Eigen::Vector2d::Constant(margin);
  const Eigen::Vector2d size = v->box_max - v->box_min;
  // About two cells per edge, at most 512 per side.
  const double target_cells = std::max(1.0, 2.0 * ne);
  v->cell = std::max(std::sqrt(size.x() * size.y() / target_cells), std::max(size.x(), size.y()) / 512.0);
  v->cell = std::max(v->cell, 1e-12);
  v->nx = std::clamp(static_cast<int>(std::ceil(size.x() / v->cell)), 1, 512);
  v->ny = std::clamp(static_cast<int>(std::ceil(size.y() / v->cell)), 1, 512);
  v->grid_min = v->box_min;
  const int ncells = v->nx * v->ny;
  // Register each edge in the cells its segment, inflated by `reg`, meets.
  const double reg = 1e-7 * (1.0 + std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff())) + 1e-7 * v->cell;
  std::vector<std::vector<int>> cells(ncells);
  for (int e = 0; e < ne; ++e) {
    const Eigen::Vector2d a = v->q[e], b = v->q[v->next_vertex[e]];
    const Eigen::Vector2d mn = a.cwiseMin(b) - Eigen::Vector2d::Constant(reg), mx = a.cwiseMax(b) + Eigen::Vector2d::Constant(reg);
    const Eigen::Vector2d d = b - a;
    const double len = d.norm();
    for (int iy = v->CellY(mn.y()); iy <= v->CellY(mx.y()); ++iy)
      for (int ix = v->CellX(mn.x()); ix <= v->CellX(mx.x()); ++ix) {
        // Separating axis: the segment's normal (the box tests are the loop bounds).
        if (len > 0.0) {
          const double x0 = v->grid_min.x() + ix * v->cell - reg, x1 = x0 + v->cell + 2 * reg;
          const double y0 = v->grid_min.y() + iy * v->cell - reg, y1 = y0 + v->cell + 2 * reg;
          double smin = 1e300, smax = -1e300;
          for (const Eigen::Vector2d& corner : {Eigen::Vector2d(x0, y0), Eigen::Vector2d(x1, y0), Eigen::Vector2d(x0, y1), Eigen::Vector2d(x1, y1)}) {
            const double s = (d.x() * (corner.y() - a.y()) - d.y() * (corner.x() - a.x())) / len;
            smin = std::min(smin, s);
            smax = std::max(smax, s);
          }
          if (smin > 0.0 || smax < 0.0) continue;
        }
        cells[iy * v->nx + ix].push_back(e);
      }
  }
  v->cell_begin.assign(ncells + 1, 0);
  for (int c = 0; c < ncells; ++c) v->cell_begin[c + 1] = v->cell_begin[c] + static_cast<int>(cells[c].size());
  v->cell_edges.clear();
  v->cell_edges.reserve(v->cell_begin[ncells]);
  for (const auto& c : cells) v->cell_edges.insert(v->cell_edges.end(), c.begin(), c.end());
  v->cell_side.assign(v->cell_edges.size(), 0);
  v->ref_dir.assign(ncells, Eigen::Vector3d::Zero());
  v->ref_inside.assign(ncells, 0);
  // Reference directions: cell centres (nudged off every edge's plane and off alignments),
  // statuses by a walk along each row from outside the box, exact orientation tests of doubles.
  const Eigen::Matrix3d world_from_cam = v->rotation.transpose();
  auto dir_at = [&](double x, double y) { return Eigen::Vector3d(world_from_cam * Eigen::Vector3d(x, y, 1.0)); };
  for (int iy = 0; iy < v->ny; ++iy) {
    const double yc = v->grid_min.y() + (iy + 0.5) * v->cell;
    Eigen::Vector3d prev = dir_at(v->grid_min.x() - v->cell, yc);
    bool inside = v->inverted;
    for (int ix = 0; ix < v->nx; ++ix) {
      const int c = iy * v->nx + ix;
      std::vector<int> walk(cells[c].begin(), cells[c].end());
      if (ix > 0) walk.insert(walk.end(), cells[c - 1].begin(), cells[c - 1].end());
      std::sort(walk.begin(), walk.end());
      walk.erase(std::unique(walk.begin(), walk.end()), walk.end());
      bool done = false;
      for (int attempt = 0; attempt < 64 && !done; ++attempt) {
        const double ox = attempt == 0 ? 0.0 : 0.37 * std::sin(1.3 * attempt + 0.2);
        const double oy = attempt == 0 ? 0.0 : 0.37 * std::cos(2.9 * attempt + 0.5);
        const Eigen::Vector3d w = dir_at(v->grid_min.x() + (ix + 0.5 + ox) * v->cell, yc + oy * v->cell);
        bool ok = true, now = inside;
        for (int e : walk) {
          const Eigen::Vector3d& da = v->dir[e];
          const Eigen::Vector3d& db = v->dir[v->next_vertex[e]];
          const int s1 = SignDet3(da, db, prev), s2 = SignDet3(da, db, w);
          if (s2 == 0) {
            ok = false;
            break;
          }
          if (s1 == s2) continue;
          const int ta = SignDet3(prev, w, da), tb = SignDet3(prev, w, db);
          if (ta == 0 || tb == 0) {
            ok = false;
            break;
          }
          if (ta != tb) now = !now;
        }
        if (!ok) continue;
        for (int k = v->cell_begin[c]; k < v->cell_begin[c + 1]; ++k) {
          const int e = v->cell_edges[k];
          v->cell_side[k] = static_cast<std::int8_t>(SignDet3(v->dir[e], v->dir[v->next_vertex[e]], w));
        }
        v->ref_dir[c] = w;
        v->ref_inside[c] = now ? 1 : 0;
        prev = w;
        inside = now;
        done = true;
      }
      if (!done) throw Inconsistency("no generic reference point in a silhouette grid cell");
    }
  }
}

Problem BuildProblem(const std::vector<ViewPolygons>& input, const AxisBox& box) {
  Problem pb;
  pb.box = box;
  pb.scale = std::max(box.min.cwiseAbs().maxCoeff(), box.max.cwiseAbs().maxCoeff());
  auto add_bounding = [&](PlaneSource s, int view) {
    s.shrink = 1;  // solid side n.X + h <= 0
    const int id = pb.planes.Add(s);
    PlaneInfo in;
    in.view = view;
    in.inner = -1;
    pb.info.push_back(in);
    pb.bounding.push_back(id);
    return id;
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int upper = 0; upper < 2; ++upper) {
      PlaneSource s;
      s.kind = PlaneKind::kBox;
      s.axis = axis;
      s.upper = upper != 0;
      s.value = box.min[axis];
      s.value2 = box.max[axis];
      add_bounding(s, kNone);
    }
  pb.views.resize(input.size());
  for (std::size_t i = 0; i < input.size(); ++i) {
    const ViewPolygons& vp = input[i];
    ViewInfo& v = pb.views[i];
    v.center = vp.camera.Center();
    v.rotation = vp.camera.cam_from_world.RotationMatrix();
    v.axis = v.rotation.row(2).transpose();
    v.inverted = vp.inverted;
    bool cuts = false;
    const double near_depth = NearDepth(vp.camera, box, &cuts);
    if (cuts) {
      PlaneSource s;
      s.kind = PlaneKind::kNear;
      s.a = v.axis;
      s.c = v.center;
      s.value = near_depth;
      add_bounding(s, static_cast<int>(i));
    }
    if (CutByFrustum(vp, box)) {
      const auto corners = FrustumCornerDirections(vp.camera);
      for (int k = 0; k < 4; ++k) {
        PlaneSource s;
        s.kind = PlaneKind::kFrustum;
        s.a = corners[k];
        s.b = corners[(k + 1) % 4];
        s.c = v.center;
        add_bounding(s, static_cast<int>(i));
      }
    }
  }
  for (std::size_t i = 0; i < input.size(); ++i) {
    const ViewPolygons& vp = input[i];
    ViewInfo& v = pb.views[i];
    const CameraIntrinsics& k = vp.camera.intrinsics;
    const Eigen::Matrix3d world_from_cam = v.rotation.transpose();
    for (const HullPolygon& poly : vp.polygons) {
      // The exact input: world ray directions of the vertices (the same doubles as the other
      // algorithms). Vertices whose two edges span one plane are dropped (same region).
      std::vector<Eigen::Vector3d> dir;
      std::vector<Eigen::Vector2d> q;
      for (const Eigen::Vector2d& px : poly.points) {
        const Eigen::Vector2d n((px.x() - k.cx) / k.fx, (px.y() - k.cy) / k.fy);
        q.push_back(n);
        dir.push_back(world_from_cam * Eigen::Vector3d(n.x(), n.y(), 1.0));
      }
      for (bool changed = true; changed && dir.size() >= 3;) {
        changed = false;
        for (std::size_t m = 0; m < dir.size() && dir.size() >= 3; ++m) {
          const std::size_t p = (m + dir.size() - 1) % dir.size(), n = (m + 1) % dir.size();
          if (SignDet3(dir[p], dir[m], dir[n]) == 0) {
            dir.erase(dir.begin() + m);
            q.erase(q.begin() + m);
            changed = true;
          }
        }
      }
      if (dir.size() < 3) continue;
      const int first = static_cast<int>(v.dir.size());
      const int n = static_cast<int>(dir.size());
      for (int m = 0; m < n; ++m) {
        v.dir.push_back(dir[m]);
        v.q.push_back(q[m]);
        v.next_vertex.push_back(first + (m + 1) % n);
        v.prev_vertex.push_back(first + (m + n - 1) % n);
      }
      for (int m = 0; m < n; ++m) {
        PlaneSource s;
        s.kind = PlaneKind::kCone;
        s.a = dir[m];
        s.b = dir[(m + 1) % n];
        s.c = v.center;
        s.shrink = static_cast<std::int8_t>(v.inverted ? 1 : -1);  // the region side shrinks
        const int id = pb.planes.Add(s);
        v.plane.push_back(id);
        PlaneInfo in;
        in.cone = true;
        in.view = static_cast<int>(i);
        in.edge = first + m;
        in.inner = static_cast<std::int8_t>(v.inverted ? -1 : 1);
        in.sigma_prev = static_cast<std::int8_t>(SignDet3(dir[(m + n - 1) % n], dir[m], dir[(m + 1) % n]));
        in.sigma_next = static_cast<std::int8_t>(SignDet3(dir[m], dir[(m + 1) % n], dir[(m + 2) % n]));
        pb.info.push_back(in);
      }
      for (int m = 0; m < n; ++m) {
        PlaneInfo& in = pb.info[v.plane[first + m]];
        in.prev = v.plane[first + (m + n - 1) % n];
        in.next = v.plane[first + (m + 1) % n];
      }
    }
    v.active = !v.plane.empty();
    if (v.active) BuildGrid(&v);
  }
  if (pb.planes.size() >= (1 << 21)) throw Error("exact hull: too many polygon edges (more than 2 million planes)");
  // View order for the viewing edges: most perpendicular optical axes first (their cones cut a
  // ray shortest).
  for (std::size_t i = 0; i < pb.views.size(); ++i) {
    std::vector<std::pair<double, int>> o;
    for (std::size_t j = 0; j < pb.views.size(); ++j)
      if (j != i && pb.views[j].active) o.emplace_back(std::abs(pb.views[i].axis.dot(pb.views[j].axis)), static_cast<int>(j));
    std::sort(o.begin(), o.end());
    for (const auto& e : o) pb.views[i].order.push_back(e.second);
  }
  return pb;
}

// The bounding region B: the box cut by the near and frustum planes, as a convex polyhedron
// whose vertices are triples of bounding planes (sides decided by the perturbed predicates).
void BuildBoundingRegion(Problem* pb, Context* ctx) {
  std::map<std::uint64_t, int> index;
  auto vertex = [&](int a, int b, int c) {
    const std::uint64_t key = Key({a, b, c});
    const auto it = index.find(key);
    if (it != index.end()) return it->second;
    BoundVertex v;
    v.planes = {a, b, c};
    std::sort(v.planes.begin(), v.planes.end());
    v.x = VertexCoordinates(pb->planes, v.planes[0], v.planes[1], v.planes[2], &ctx->stats);
    const int id = static_cast<int>(pb->b_vertices.size());
    pb->b_vertices.push_back(v);
    index.emplace(key, id);
    return id;
  };
  // Box faces (planes 0..5: axis-major, min then max), corners counter-clockwise from outside.
  struct Face {
    int plane;
    std::vector<int> cycle;
  };
  std::vector<Face> faces;
  for (int axis = 0; axis < 3; ++axis)
    for (int upper = 0; upper < 2; ++upper) {
      const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
      const int uv_up[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
      const int uv_dn[4][2] = {{0, 0}, {0, 1}, {1, 1}, {1, 0}};
      Face f;
      f.plane = 2 * axis + upper;
      for (int k = 0; k < 4; ++k) {
        const int* uv = upper ? uv_up[k] : uv_dn[k];
        std::array<int, 3> side{};
        side[axis] = upper;
        side[a1] = uv[0];
        side[a2] = uv[1];
        f.cycle.push_back(vertex(0 + side[0], 2 + side[1], 4 + side[2]));
      }
      faces.push_back(f);
    }
  CGAL::Protect_FPU_rounding<true> guard;
  for (int cut : pb->bounding) {
    if (cut < 6) continue;
    std::vector<int> side(pb->b_vertices.size(), 0);
    auto side_of = [&](int v) {
      if (v >= static_cast<int>(side.size())) side.resize(v + 1, 0);
      if (side[v] == 0) {
        const BoundVertex& bv = pb->b_vertices[v];
        VertexRef r{bv.planes[0], bv.planes[1], bv.planes[2], bv.x, 0};
        r.det3 = SignDet3(pb->planes, r.a, r.b, r.c, &ctx->stats);
        side[v] = ctx->SideOfVertex(r, cut);
      }
      return side[v];
    };
    bool any_out = false, any_in = false;
    for (const Face& f : faces)
      for (int v : f.cycle) (side_of(v) > 0 ? any_out : any_in) = true;
    if (!any_out) continue;
    if (!any_in) {
      pb->b_empty = true;
      return;
    }
    std::vector<Face> kept;
    std::map<int, int> cap_next;
    for (const Face& f : faces) {
      Face g;
      g.plane = f.plane;
      const std::size_t n = f.cycle.size();
      for (std::size_t k = 0; k < n; ++k) {
        const int v = f.cycle[k], w = f.cycle[(k + 1) % n];
        const bool vin = side_of(v) < 0, win = side_of(w) < 0;
        if (vin) g.cycle.push_back(v);
        if (vin != win) {
          // The edge's line: the face's plane and the other plane the two vertices share.
          const auto& pv = pb->b_vertices[v].planes;
          const auto& pw = pb->b_vertices[w].planes;
          int other = kNone;
          for (int p : pv)
            if (p != f.plane && std::find(pw.begin(), pw.end(), p) != pw.end()) other = p;
          if (other == kNone) throw Inconsistency("bounding region edge without a second plane");
          const int nv = vertex(f.plane, other, cut);
          g.cycle.push_back(nv);
        }
      }
      if (g.cycle.size() < 3) continue;
      kept.push_back(std::move(g));
    }
    // Cap cycle: each kept face that was cut runs ..., out_vertex, in_vertex, ... along the cut
    // line; the cap (outward normal of the cut plane) runs in_vertex -> out_vertex.
    for (Face& g : kept) {
      const std::size_t n = g.cycle.size();
      for (std::size_t k = 0; k < n; ++k) {
        const int a = g.cycle[k], b = g.cycle[(k + 1) % n];
        const auto& pa = pb->b_vertices[a].planes;
        const auto& pbv = pb->b_vertices[b].planes;
        const bool a_new = std::find(pa.begin(), pa.end(), cut) != pa.end();
        const bool b_new = std::find(pbv.begin(), pbv.end(), cut) != pbv.end();
        if (a_new && b_new) cap_next[b] = a;
      }
    }
    Face cap;
    cap.plane = cut;
    if (!cap_next.empty()) {
      const int start = cap_next.begin()->first;
      int v = start;
      do {
        cap.cycle.push_back(v);
        const auto it = cap_next.find(v);
        if (it == cap_next.end() || cap.cycle.size() > cap_next.size()) throw Inconsistency("bounding region cap is not a cycle");
        v = it->second;
      } while (v != start);
      if (cap.cycle.size() != cap_next.size()) throw Inconsistency("bounding region cap has several cycles");
      kept.push_back(cap);
    }
    faces = std::move(kept);
  }
  std::map<std::pair<int, int>, int> seen;
  for (const Face& f : faces)
    for (std::size_t k = 0; k < f.cycle.size(); ++k) {
      int a = f.cycle[k], b = f.cycle[(k + 1) % f.cycle.size()];
      if (a > b) std::swap(a, b);
      if (seen.emplace(std::make_pair(a, b), 1).second) pb->b_edges.push_back({a, b});
    }
}

// ---------------------------------------------------------------------------------------------
// The hull's vertices and edges.

struct HullVertex {
  std::array<int, 3> planes;          // sorted
  std::array<int, 3> neighbour{kNone, kNone, kNone};  // slot k: the edge on the two planes other than planes[k]
  std::array<std::int8_t, 3> dir{0, 0, 0};  // slot k: direction to the neighbour along u = n_x x n_y (x < y the two planes)
  std::array<IA, 3> x;
};

struct Segment {     // a hull edge found on a line: from V(a, b, lo) to V(a, b, hi), along +u
  int a, b, lo, hi;
};

class Builder {
 public:
  Builder(const Problem& pb, Context* ctx) : pb_(pb), ctx_(ctx) {}

  int GetVertex(int a, int b, int c, bool* created = nullptr) {
    const std::uint64_t key = Key({a, b, c});
    const auto it = index_.find(key);
    if (it != index_.end()) {
      if (created) *created = false;
      return it->second;
    }
    HullVertex v;
    v.planes = {a, b, c};
    std::sort(v.planes.begin(), v.planes.end());
    v.x = VertexCoordinates(pb_.planes, v.planes[0], v.planes[1], v.planes[2], &ctx_->stats);
    const int id = static_cast<int>(vertices_.size());
    vertices_.push_back(v);
    index_.emplace(key, id);
    if (created) *created = true;
    return id;
  }
  static int SlotOf(const HullVertex& v, int x, int y) {
    for (int k = 0; k < 3; ++k)
      if (v.planes[k] != x && v.planes[k] != y) return k;
    return kNone;
  }
  // Links v and w along the line of planes (x, y); `dir_vw`: direction from v to w along
  // u = n_min(x,y) x n_max(x,y).
  void Link(int v, int w, int x, int y, int dir_vw) {
    HullVertex& hv = vertices_[v];
    HullVertex& hw = vertices_[w];
    const int kv = SlotOf(hv, x, y), kw = SlotOf(hw, x, y);
    if (kv == kNone || kw == kNone) throw Inconsistency("edge endpoints do not share its planes");
    if ((hv.neighbour[kv] != kNone && hv.neighbour[kv] != w) || (hw.neighbour[kw] != kNone && hw.neighbour[kw] != v))
      throw Inconsistency("a hull vertex got two edges on one line (inconsistent predicates)");
    hv.neighbour[kv] = w;
    hv.dir[kv] = static_cast<std::int8_t>(dir_vw);
    hw.neighbour[kw] = v;
    hw.dir[kw] = static_cast<std::int8_t>(-dir_vw);
  }
  void AddSegment(const Segment& s) {
    const int v = GetVertex(s.a, s.b, s.lo), w = GetVertex(s.a, s.b, s.hi);
    Link(v, w, s.a, s.b, s.a < s.b ? 1 : -1);
  }

  // Inner sign of plane c for the edge on L(x, y): the side of c the hull edge lies on.
  int Kappa(int c, int x, int y) const {
    for (int f : {x, y}) {
      const PlaneInfo& in = pb_.info[f];
      if (!in.cone) continue;
      if (c == in.prev) return in.sigma_prev;
      if (c == in.next) return in.sigma_next;
    }
    return pb_.info[c].inner;
  }

  // Follows the edge of vertex v in slot k to its other end.
  void Trace(int v, int k);
  void TraceAll(ExactHullSummary* s, Progress* progress);
  std::vector<HullVertex>& vertices() { return vertices_; }

 private:
  void Consider(const LineFrame& L, int p, bool wedge_test, int delta, OnLine* best);

  const Problem& pb_;
  Context* ctx_;
  std::vector<HullVertex> vertices_;
  std::unordered_map<std::uint64_t, int> index_;
  std::vector<int> candidates_;
};

void Builder::Consider(const LineFrame& L, int p, bool wedge_test, int delta, OnLine* best) {
  const OnLine cp = ctx_->Cached(L, p);
  if (cp.g_sign == 0) return;
  // Beyond the anchor in direction delta: sign(t_p - t_anchor) = -sign(f_p(anchor)) sign(G_p).
  if (-ctx_->SideAtAnchor(L, cp) * cp.g_sign != delta) return;
  if (best->plane != kNone && delta * ctx_->Order(L, cp, *best) >= 0) return;
  if (wedge_test) {
    const PlaneInfo& in = pb_.info[p];
    if (ctx_->SideAtCrossing(L, cp, ctx_->Cached(L, in.prev)) != in.sigma_prev) return;
    if (ctx_->SideAtCrossing(L, cp, ctx_->Cached(L, in.next)) != in.sigma_next) return;
  }
  *best = cp;
}

void Builder::Trace(int v, int k) {
  const HullVertex hv = vertices_[v];
  const int z = hv.planes[k];
  int x = kNone, y = kNone;
  for (int m = 0; m < 3; ++m)
    if (m != k) (x == kNone ? x : y) = hv.planes[m];
  LineFrame L;
  L.a = x;
  L.b = y;
  L.anchor = hv.x;
  L.u = CrossN(pb_.planes.interval(x), pb_.planes.interval(y));
  L.anchor_plane = z;
  ctx_->NewLine();
  const OnLine cz = ctx_->Eval(L, z);
  L.anchor_det3 = cz.g_sign;
  if (cz.g_sign == 0) throw Inconsistency("a hull vertex on three planes without a common point");
  const int delta = Kappa(z, x, y) * cz.g_sign;
  OnLine best;
  const PlaneInfo& ix = pb_.info[x];
  const PlaneInfo& iy = pb_.info[y];
  // The faces' own wedges.
  for (const PlaneInfo* in : {&ix, &iy}) {
    if (!in->cone) continue;
    for (int w : {in->prev, in->next})
      if (w != z) Consider(L, w, false, delta, &best);
  }
  const Eigen::Vector3d A = Mid(hv.x);
  const Eigen::Vector3d u(0.5 * (L.u[0].inf() + L.u[0].sup()), 0.5 * (L.u[1].inf() + L.u[1].sup()), 0.5 * (L.u[2].inf() + L.u[2].sup()));
  auto end_point = [&]() -> Eigen::Vector3d {
    if (best.plane == kNone) return A + delta * 4.0 * pb_.scale / std::max(u.norm(), 1e-300) * u;
    const double F = 0.5 * (best.F.inf() + best.F.sup()), G = 0.5 * (best.G.inf() + best.G.sup());
    return A - (F / G) * u;
  };
  // The bounding planes (skipping those the segment stays clearly inside of).
  {
    const Eigen::Vector3d Y = end_point();
    const double len = (Y - A).norm();
    for (int p : pb_.bounding) {
      if (p == x || p == y || p == z) continue;
      const IntervalPlane& ip = pb_.planes.interval(p);
      const Eigen::Vector3d n(ip.n[0].inf(), ip.n[1].inf(), ip.n[2].inf());
      const double f = n.dot(A) + ip.h.inf();
      if (best.plane != kNone && f + n.norm() * len < -1e-9 * (n.norm() * pb_.scale + std::abs(ip.h.inf()))) continue;
      Consider(L, p, false, delta, &best);
    }
  }
  if (best.plane == kNone) throw Inconsistency("a hull edge that leaves the bounding region nowhere");
  // Faces of the other views (first the view of z: the edge often ends at one of its rays), in
  // rounds over growing prefixes of the segment to the current end: a round that ends with the
  // end inside its prefix has seen every crossing before it.
  const int first_view = pb_.info[z].cone ? pb_.info[z].view : kNone;
  const Eigen::Vector3d Y0 = end_point();
  double done = 0.0;  // fraction of A -> Y0 examined in every view
  for (double reach : {1.0 / 16.0, 1.0 / 4.0, 1.0}) {
    ctx_->BeginGather();
    const Eigen::Vector3d P = A + done * (Y0 - A), Q = A + reach * (Y0 - A);
    for (int jj = -1; jj < static_cast<int>(pb_.views.size()); ++jj) {
      const int j = jj < 0 ? first_view : jj;
      if (j == kNone || (jj >= 0 && j == first_view)) continue;
      const ViewInfo& view = pb_.views[j];
      if (!view.active || (ix.cone && ix.view == j) || (iy.cone && iy.view == j)) continue;
      double dp = 0.0, dq = 0.0;
      const Eigen::Vector2d qp = view.Project(P, &dp), qq = view.Project(Q, &dq);
      if (!(dp > 0.0) || !(dq > 0.0)) throw Inconsistency("a hull edge behind a camera");
      const double m = 1e-7 * (1.0 + std::max(qp.cwiseAbs().maxCoeff(), qq.cwiseAbs().maxCoeff())) +
                       8.0 * Radius(hv.x) / std::min(dp, dq) * (1.0 + qp.cwiseAbs().maxCoeff());
      candidates_.clear();
      ctx_->GatherMore(j, qp, qq, m, &candidates_);
      for (int e : candidates_) {
        const int g = view.plane[e];
        if (g == z || !MayCross(qp, qq, view.q[e], view.q[view.next_vertex[e]], m)) continue;
        Consider(L, g, true, delta, &best);
      }
    }
    done = reach;
    // The end within the examined prefix (with a margin for the doubles): no crossing missed.
    const Eigen::Vector3d Y = end_point();
    if ((Y - A).norm() < 0.99 * reach * (Y0 - A).norm()) break;
  }
  bool created = false;
  const int w = GetVertex(x, y, best.plane, &created);
  Link(v, w, x, y, delta);
}

void Builder::TraceAll(ExactHullSummary* s, Progress* progress) {
  std::deque<std::pair<int, int>> queue;
  for (int v = 0; v < static_cast<int>(vertices_.size()); ++v)
    for (int k = 0; k < 3; ++k)
      if (vertices_[v].neighbour[k] == kNone) queue.emplace_back(v, k);
  std::size_t traced = 0;
  CGAL::Protect_FPU_rounding<true> guard;
  while (!queue.empty()) {
    const auto [v, k] = queue.front();
    queue.pop_front();
    if (vertices_[v].neighbour[k] != kNone) continue;
    const std::size_t before = vertices_.size();
    Trace(v, k);
    ++traced;
    // The number of hull edges is not known in advance: the count, the rate and what is queued.
    if ((traced & 255) == 0 && progress->Active()) progress->Step(traced, std::to_string(queue.size()) + " open ends queued");
    if (vertices_.size() > (std::size_t{1} << 28)) throw Inconsistency("the hull's vertex count does not stay finite");
    for (std::size_t w = before; w < vertices_.size(); ++w)
      for (int m = 0; m < 3; ++m)
        if (vertices_[w].neighbour[m] == kNone) queue.emplace_back(static_cast<int>(w), m);
  }
  s->traced_edges = traced;
}

// ---------------------------------------------------------------------------------------------
// Viewing edges and the bounding region's edges: intervals of a line inside every cone.

struct Span {
  OnLine lo, hi;
};

class LineClipper {
 public:
  LineClipper(const Problem& pb, Context* ctx) : pb_(pb), ctx_(ctx) {}

  // Intersects `spans` (disjoint, sorted along u) with the region of view j.
  void ClipToView(const LineFrame& L, int j, std::vector<Span>* spans) {
    if (spans->empty()) return;
    ctx_->NewLine();
    const ViewInfo& v = pb_.views[j];
    const OnLine lo = spans->front().lo, hi = spans->back().hi;
    const VertexRef vlo = ctx_->MakeVertex(L, lo), vhi = ctx_->MakeVertex(L, hi);
    const bool inside0 = ctx_->InsideView(j, vlo);
    double d0 = 0.0, d1 = 0.0;
    const Eigen::Vector2d q0 = v.Project(Mid(vlo.x), &d0), q1 = v.Project(Mid(vhi.x), &d1);
    const double m = 1e-7 * (1.0 + std::max(q0.cwiseAbs().maxCoeff(), q1.cwiseAbs().maxCoeff())) +
                     8.0 * std::max(Radius(vlo.x) / d0, Radius(vhi.x) / d1) * (1.0 + std::max(q0.cwiseAbs().maxCoeff(), q1.cwiseAbs().maxCoeff()));
    ctx_->Gather(j, q0, q1, m, &candidates_);
    crossings_.clear();
    auto eval = [&](int p) -> const OnLine& { return ctx_->Cached(L, p); };
    for (int e : candidates_) {
      if (!MayCross(q0, q1, v.q[e], v.q[v.next_vertex[e]], m)) continue;
      const int g = v.plane[e];
      const OnLine cg = eval(g);
      if (cg.g_sign == 0) continue;
      if (ctx_->Order(L, cg, lo) <= 0 || ctx_->Order(L, cg, hi) >= 0) continue;
      const PlaneInfo& in = pb_.info[g];
      if (ctx_->SideAtCrossing(L, cg, eval(in.prev)) != in.sigma_prev) continue;
      if (ctx_->SideAtCrossing(L, cg, eval(in.next)) != in.sigma_next) continue;
      crossings_.push_back(cg);
    }
    std::sort(crossings_.begin(), crossings_.end(), [&](const OnLine& a, const OnLine& b) { return ctx_->Order(L, a, b) < 0; });
    // The view's inside intervals within [lo, hi].
    inside_.clear();
    bool in = inside0;
    OnLine start = lo;
    for (const OnLine& c : crossings_) {
      if (in) inside_.push_back({start, c});
      in = !in;
      start = c;
    }
    if (in) inside_.push_back({start, hi});
    // Intersection of the two sorted interval lists.
    result_.clear();
    std::size_t a = 0, b = 0;
    while (a < spans->size() && b < inside_.size()) {
      const Span& s = (*spans)[a];
      const Span& t = inside_[b];
      const OnLine& l = ctx_->Order(L, s.lo, t.lo) >= 0 ? s.lo : t.lo;
      const int hi_cmp = ctx_->Order(L, s.hi, t.hi);
      const OnLine& h = hi_cmp <= 0 ? s.hi : t.hi;
      if (ctx_->Order(L, l, h) < 0) result_.push_back({l, h});
      if (hi_cmp <= 0) ++a;
      if (hi_cmp >= 0) ++b;
    }
    spans->swap(result_);
  }

 private:
  const Problem& pb_;
  Context* ctx_;
  std::vector<int> candidates_;
  std::vector<OnLine> crossings_;
  std::vector<Span> inside_, result_;
};

// The viewing edges of the ray of vertex `vertex` of view i.
void ViewingEdgesOfRay(const Problem& pb, Context* ctx, LineClipper* clipper, int i, int vertex, std::vector<Segment>* out) {
  const ViewInfo& v = pb.views[i];
  LineFrame L;
  L.a = v.plane[v.prev_vertex[vertex]];
  L.b = v.plane[vertex];
  for (int k = 0; k < 3; ++k) L.anchor[k] = IA(v.center[k]);
  L.u = CrossN(pb.planes.interval(L.a), pb.planes.interval(L.b));
  // The interval inside B.
  OnLine lo, hi, witness;
  std::vector<OnLine> parallel;
  for (int p : pb.bounding) {
    const OnLine c = ctx->Eval(L, p);
    if (c.g_sign == 0) {
      parallel.push_back(c);
      continue;
    }
    witness = c;
    if (c.g_sign > 0) {  // f grows along u: the line leaves the solid side here
      if (hi.plane == kNone || ctx->Order(L, c, hi) < 0) hi = c;
    } else {
      if (lo.plane == kNone || ctx->Order(L, c, lo) > 0) lo = c;
    }
  }
  if (lo.plane == kNone || hi.plane == kNone) return;
  for (const OnLine& p : parallel)
    if (ctx->SideOfParallel(L, p, witness) > 0) return;
  if (ctx->Order(L, lo, hi) >= 0) return;
  std::vector<Span> spans{{lo, hi}};
  for (int j : v.order) {
    clipper->ClipToView(L, j, &spans);
    if (spans.empty()) return;
  }
  for (const Span& s : spans) out->push_back({L.a, L.b, s.lo.plane, s.hi.plane});
}

// The hull's segments on the bounding region's edges.
void SegmentsOnBoundEdge(const Problem& pb, Context* ctx, LineClipper* clipper, const std::array<int, 2>& edge,
                         std::vector<Segment>* out) {
  const BoundVertex& p = pb.b_vertices[edge[0]];
  const BoundVertex& q = pb.b_vertices[edge[1]];
  std::array<int, 2> line{kNone, kNone};
  int pe = kNone, qe = kNone;
  for (int a : p.planes) {
    if (std::find(q.planes.begin(), q.planes.end(), a) != q.planes.end())
      (line[0] == kNone ? line[0] : line[1]) = a;
    else
      pe = a;
  }
  for (int b : q.planes)
    if (b != line[0] && b != line[1]) qe = b;
  if (line[1] == kNone || pe == kNone || qe == kNone) throw Inconsistency("bounding region edge without two common planes");
  LineFrame L;
  L.a = line[0];
  L.b = line[1];
  L.anchor = p.x;
  L.u = CrossN(pb.planes.interval(L.a), pb.planes.interval(L.b));
  L.anchor_plane = pe;
  OnLine cp = ctx->Eval(L, pe), cq = ctx->Eval(L, qe);
  L.anchor_det3 = cp.g_sign;
  if (cp.g_sign == 0 || cq.g_sign == 0) throw Inconsistency("bounding region vertex without a common point");
  if (ctx->Order(L, cp, cq) > 0) std::swap(cp, cq);
  std::vector<Span> spans{{cp, cq}};
  for (int j = 0; j < static_cast<int>(pb.views.size()); ++j) {
    if (!pb.views[j].active) continue;
    clipper->ClipToView(L, j, &spans);
    if (spans.empty()) return;
  }
  for (const Span& s : spans) out->push_back({L.a, L.b, s.lo.plane, s.hi.plane});
}

}  // namespace
}  // namespace hull_detail

TriangleMesh ComputeExactVisualHullViewingEdges(const std::vector<ViewPolygons>& views, const AxisBox& box,
                                                const ExactHullOptions& options, ExactHullSummary* summary) {
  using namespace hull_detail;
  const Stopwatch watch;
  ExactHullSummary& s = *summary;
  s.algorithm = ExactHullAlgorithm::kViewingEdges;
  try {
    Problem pb = BuildProblem(views, box);
    Context main_ctx(pb);
    BuildBoundingRegion(&pb, &main_ctx);
    s.cone_faces = static_cast<std::size_t>(pb.planes.size());
    if (pb.b_empty) {
      s.status = ExactHullStatus::kEmpty;
      s.message = "the bounding region (box cut by the near and frustum planes) is empty";
      s.time_ms = watch.ElapsedMs();
      return {};
    }
    // Viewing edges (views in parallel) and the segments on the bounding region's edges.
    std::vector<std::vector<Segment>> per_view(pb.views.size());
    tbb::enumerable_thread_specific<Context> contexts([&] { return Context(pb); });
    std::size_t active_views = 0;
    for (const ViewInfo& v : pb.views) active_views += v.active;
    Progress view_progress("exact hull: viewing edges", active_views, options.progress, "views");
    view_progress.SetFirstLineAfter(1.0);
    auto run_view = [&](int i) {
      Context& ctx = contexts.local();
      LineClipper clipper(pb, &ctx);
      CGAL::Protect_FPU_rounding<true> guard;
      const ViewInfo& v = pb.views[i];
      for (int vertex = 0; vertex < v.NumEdges(); ++vertex) ViewingEdgesOfRay(pb, &ctx, &clipper, i, vertex, &per_view[i]);
      view_progress.Add();
    };
    const int threads = options.num_threads > 0 ? options.num_threads : static_cast<int>(tbb::this_task_arena::max_concurrency());
    if (threads == 1) {
      for (int i = 0; i < static_cast<int>(pb.views.size()); ++i)
        if (pb.views[i].active) run_view(i);
    } else {
      tbb::global_control control(tbb::global_control::max_allowed_parallelism, threads);
      tbb::parallel_for(0, static_cast<int>(pb.views.size()), [&](int i) {
        if (pb.views[i].active) run_view(i);
      });
    }
    std::vector<Segment> bound_segments;
    {
      LineClipper clipper(pb, &main_ctx);
      CGAL::Protect_FPU_rounding<true> guard;
      for (const auto& e : pb.b_edges) SegmentsOnBoundEdge(pb, &main_ctx, &clipper, e, &bound_segments);
    }
    Builder builder(pb, &main_ctx);
    {
      CGAL::Protect_FPU_rounding<true> guard;
      for (const auto& segs : per_view) {
        s.viewing_edges += segs.size();
        for (const Segment& seg : segs) builder.AddSegment(seg);
      }
      s.viewing_edges += bound_segments.size();
      for (const Segment& seg : bound_segments) builder.AddSegment(seg);
    }
    view_progress.Done();
    {
      Progress trace_progress("exact hull: tracing", 0, options.progress, "edges");
      trace_progress.SetFirstLineAfter(1.0);
      builder.TraceAll(&s, &trace_progress);
      trace_progress.Step(s.traced_edges);
      trace_progress.Done();
    }
    // Faces: per plane, the cycles of the edges on it, counter-clockwise seen from outside.
    std::vector<HullVertex>& hv = builder.vertices();
    TriangleMesh mesh;
    mesh.vertices.reserve(hv.size());
    for (const HullVertex& v : hv) mesh.vertices.push_back(Mid(v.x));
    std::vector<std::vector<std::vector<int>>> cycles_of_plane(pb.planes.size());
    std::vector<std::uint8_t> visited(hv.size(), 0);
    std::vector<int> planes_with_faces;
    for (int v0 = 0; v0 < static_cast<int>(hv.size()); ++v0) {
      for (int k0 = 0; k0 < 3; ++k0) {
        if (visited[v0] & (1u << k0)) continue;
        const int p = hv[v0].planes[k0];
        std::vector<int> cycle;
        int cur = v0, kp = k0;
        int slot = (k0 + 1) % 3;  // a slot whose line lies on p
        // Orientation of the first step.
        int first_dir = 0, first_other = kNone;
        {
          const HullVertex& h = hv[v0];
          first_other = h.planes[3 - k0 - slot];
          first_dir = h.dir[slot];
        }
        do {
          visited[cur] |= static_cast<std::uint8_t>(1u << kp);
          cycle.push_back(cur);
          const HullVertex& h = hv[cur];
          const int q = h.planes[3 - kp - slot];  // the other plane of this edge
          const int nxt = h.neighbour[slot];
          if (nxt == kNone) throw Inconsistency("a hull vertex with an open edge");
          const HullVertex& hn = hv[nxt];
          int kpn = kNone, kq = kNone;
          for (int m = 0; m < 3; ++m) {
            if (hn.planes[m] == p) kpn = m;
            if (hn.planes[m] == q) kq = m;
          }
          if (kpn == kNone || kq == kNone) throw Inconsistency("face walk left its plane");
          const int in_slot = 3 - kpn - kq;
          slot = 3 - kpn - in_slot;  // the slot whose line holds p and the third plane
          cur = nxt;
          kp = kpn;
          if (cycle.size() > hv.size()) throw Inconsistency("face walk does not close");
        } while (cur != v0 || kp != k0);
        // Counter-clockwise along L(p, q) seen from outside: -kappa(q | p) omega_p along n_p x n_q,
        // omega_p = -inner(p).
        const int q = first_other;
        int kappa_q = pb.info[q].inner;
        if (pb.info[p].cone) {
          if (q == pb.info[p].prev) kappa_q = pb.info[p].sigma_prev;
          if (q == pb.info[p].next) kappa_q = pb.info[p].sigma_next;
        }
        const int omega = -pb.info[p].inner;
        int ccw = -kappa_q * omega;    // along n_p x n_q
        if (p > q) ccw = -ccw;         // the slot's direction is along n_min x n_max
        if (first_dir != ccw) std::reverse(cycle.begin() + 1, cycle.end());
        if (cycles_of_plane[p].empty()) planes_with_faces.push_back(p);
        cycles_of_plane[p].push_back(std::move(cycle));
      }
    }
    for (int p : planes_with_faces) {
      const IntervalPlane& ip = pb.planes.interval(p);
      Eigen::Vector3d normal(0.5 * (ip.n[0].inf() + ip.n[0].sup()), 0.5 * (ip.n[1].inf() + ip.n[1].sup()),
                             0.5 * (ip.n[2].inf() + ip.n[2].sup()));
      normal *= -pb.info[p].inner;  // outward
      if (!TriangulateFace(cycles_of_plane[p], mesh.vertices, normal, &mesh.faces)) ++s.degenerate_faces;
    }
    s.faces_on_hull = planes_with_faces.size();
    PredicateStats stats = main_ctx.stats;
    for (const Context& c : contexts) stats.Add(c.stats);
    s.exact_predicates = stats.exact_det3 + stats.exact_det4 + stats.exact_vertices;
    s.perturbed_predicates = stats.perturbed;
    s.time_ms = watch.ElapsedMs();
    FillSummaryFromMesh(mesh, &s);
    return mesh;
  } catch (const Inconsistency& e) {
    s.status = ExactHullStatus::kFailed;
    s.message = std::string("internal inconsistency of the viewing-edge hull: ") + e.what();
    s.time_ms = watch.ElapsedMs();
    return {};
  }
}

}  // namespace fvg
