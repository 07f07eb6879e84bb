// Exact visual hull, per-face algorithm (ExactHullAlgorithm::kFaces; see exact_hull.h and
// docs/exact-hull.md): one exact 2D arrangement per candidate face. The problem is built in
// exact_hull_faces_problem.cpp, the exact geometry of a face's plane is in
// exact_hull_faces_points.cpp; this file has the arrangement, the cell classification and the
// triangulation of each face (ProcessFace, in phases), and the stitching of all faces.
#include <CGAL/Arr_consolidated_curve_data_traits_2.h>
#include <CGAL/Arr_naive_point_location.h>
#include <CGAL/Arr_segment_traits_2.h>
#include <CGAL/Arrangement_2.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <unordered_map>

#include "faces_exact_points.h"
#include "fvg/core/demand.h"
#include "fvg/core/error.h"
#include "fvg/core/progress.h"
#include "fvg/hull/exact_hull.h"
#include "mark_domains.h"

namespace fvg {
namespace hull_detail::faces {
namespace {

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
using CDT = hull_detail::NestingCdt<K>;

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

// Even-odd test (double precision) of the projection of X against view v's polygons; false
// `reliable` when it is within 1e-9 of an edge.
bool SeedInsideView(const ViewData& v, const Eigen::Vector3d& X, bool* reliable) {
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

// The work on one candidate face, in phases (ProcessFace below): each phase returns false when
// the face turns out to carry no part of the hull.
struct FaceWork {
  FaceWork(const Problem& problem, const Candidate& candidate)
      : pb(problem), cand(candidate), plane(MakeExactPlane(problem, candidate.plane)),
        ch(MakeChart(plane, &problem, candidate.plane)), nv(static_cast<int>(problem.views.size())),
        approx_tol(1e-11 * std::max(problem.box.min.cwiseAbs().maxCoeff(), problem.box.max.cwiseAbs().maxCoeff())) {
    if (ch.direct()) W.chart = &ch;
  }
  const Problem& pb;
  const Candidate& cand;
  const ExactPlane plane;
  const Chart ch;
  const int nv;
  const double approx_tol;  // see Approx: far below the 1e-9 margins of the double steps
  ConvexPolygon W;                   // the face's region before the other cones' concave parts
  std::vector<Eigen::Vector3d> w3;   // W's corners in double (culling)
  std::vector<Point2> seeds;         // interior points of W
  std::size_t seed_index = 0;        // the seed in use (its tests reliable in every view)
  std::vector<std::uint8_t> seed_inside;  // per view: the seed inside its region
  std::vector<std::vector<int>> per_view;  // candidate edges per view
  std::vector<Line2> outer;          // a rectangle around W
  std::vector<Traits::Curve_2> curves;
  FaceOutput out;

  Eigen::Vector3d LiftApprox(const Point2& p) const { return Lift(ch, Approx(p.x(), approx_tol), Approx(p.y(), approx_tol)); }
  void UpdateCorners() {
    w3.clear();
    for (const Point2& p : W.vertices) w3.push_back(LiftApprox(p));
  }
};

// Phase 1: W = the chart rectangle of the box clipped by the bounding planes, the face's own
// wedge and every other view's convex-hull planes that are polygon edges.
bool ClipFaceRegion(FaceWork& f) {
  const Problem& pb = f.pb;
  const Chart& ch = f.ch;
  ConvexPolygon& W = f.W;
  {
    const double x0 = pb.box.min[ch.a0], x1 = pb.box.max[ch.a0];
    const double y0 = pb.box.min[ch.a1], y1 = pb.box.max[ch.a1];
    const double mx = 0.5 * (x1 - x0) + 1.0, my = 0.5 * (y1 - y0) + 1.0;
    const double X0 = x0 - mx, X1 = x1 + mx, Y0 = y0 - my, Y1 = y1 + my;
    W.edges = {DoubleLine(0, 1, -Y0, -1), DoubleLine(-1, 0, X1, -1), DoubleLine(0, -1, Y1, -1),
               DoubleLine(1, 0, -X0, -1)};
    W.UpdateVertices();
  }
  // Bounding planes that W lies clearly inside of (most near and frustum planes) are skipped in
  // double: the clip would keep W unchanged, so nothing exact is built for them.
  bool corners_valid = false;
  for (int bp : pb.bounding_planes) {
    if (bp == f.cand.plane) continue;
    if (ch.direct()) {
      if (!corners_valid) {
        f.UpdateCorners();
        corners_valid = true;
      }
      const std::array<double, 4>& d = pb.dplanes[bp];
      const Eigen::Vector3d nd(d[0], d[1], d[2]);
      bool clearly_inside = true;
      for (const Eigen::Vector3d& X : f.w3)
        if (!(nd.dot(X) + d[3] < -1e-9 * (nd.norm() * X.norm() + std::abs(d[3])))) {
          clearly_inside = false;
          break;
        }
      if (clearly_inside) continue;
      corners_valid = false;
    }
    const ExactPlane e = MakeExactPlane(pb, bp);
    Line2 l = Negated(Restrict(ch, e.n, e.h, bp, bp));  // keep n.X + h <= 0
    if (CGAL::sign(l.a) == CGAL::ZERO && CGAL::sign(l.b) == CGAL::ZERO) {
      if (CGAL::sign(l.c) == CGAL::NEGATIVE) return false;  // the whole plane is outside
      continue;
    }
    Clip(&W, l);
    if (W.empty()) return false;
  }
  const PlaneDef& def = pb.planes[f.cand.plane];
  if (def.kind == PlaneKind::kCone) {
    const ViewData& v = pb.views[def.view];
    const auto wedge = WedgePlanesOf<FT>(pb, f.cand.plane);
    const int n_edges = static_cast<int>(v.directions[def.contour].size());
    const int base = v.contour_first_plane[def.contour];
    const int next_plane = base + (def.edge + 1) % n_edges;            // contains ray b (alpha = 0)
    const int prev_plane = base + (def.edge + n_edges - 1) % n_edges;  // contains ray a (beta = 0)
    Clip(&W, Restrict(ch, wedge[0].n, wedge[0].h, next_plane, pb.aux_base + 2 * f.cand.plane));
    if (W.empty()) return false;
    Clip(&W, Restrict(ch, wedge[1].n, wedge[1].h, prev_plane, pb.aux_base + 2 * f.cand.plane + 1));
    if (W.empty()) return false;
  }
  for (const Line2& e : W.edges) FVG_DEMAND(e.label != -1, "exact hull: a face is not bounded by the box");
  // Every other view's region lies inside the cone of its polygons' convex hull. Only hull planes
  // that are polygon edges clip W (docs/exact-hull.md: the other supporting planes of the convex
  // hull leave cracks in near-degenerate configurations); a double test with a wide margin skips
  // those W lies clearly inside of.
  f.UpdateCorners();
  for (int j = 0; j < f.nv; ++j) {
    if (j == f.cand.own_view) continue;
    const ViewData& v = pb.views[j];
    for (const auto& hp : v.hull) {
      if (hp.label == kFake) continue;
      const Eigen::Vector3d nd = hp.da.cross(hp.db);
      bool clearly_inside = true;
      for (const Eigen::Vector3d& X : f.w3) {
        const Eigen::Vector3d r = X - v.center;
        if (!(nd.dot(r) > 1e-9 * nd.norm() * r.norm())) {
          clearly_inside = false;
          break;
        }
      }
      if (clearly_inside) continue;
      const ExactPlane h = ConePlane<FT>(hp.da, hp.db, v.center);
      const Line2 l = Restrict(ch, h.n, h.h, hp.label, hp.label);
      if (CGAL::sign(l.a) == CGAL::ZERO && CGAL::sign(l.b) == CGAL::ZERO) {
        if (CGAL::sign(l.c) == CGAL::NEGATIVE) return false;
        continue;
      }
      Clip(&W, l);
      if (W.empty()) return false;
      f.UpdateCorners();
    }
  }
  return true;
}

// Whether seed s is reliable (not within 1e-9 of a polygon edge) in every other view; fills
// seed_inside.
bool TestSeed(FaceWork& f, std::size_t s) {
  const Eigen::Vector3d X = f.LiftApprox(f.seeds[s]);
  for (int j = 0; j < f.nv; ++j) {
    if (j == f.cand.own_view) continue;
    bool reliable = true;
    f.seed_inside[j] = SeedInsideView(f.pb.views[j], X, &reliable) ? 1 : 0;
    if (!reliable) return false;
  }
  return true;
}

// Phase 2: seed points inside W (centroid, then points towards the corners); the first whose
// tests are reliable in every view gives each view's inside/outside status.
void ChooseSeed(FaceWork& f) {
  FT sx(0), sy(0);
  for (const Point2& p : f.W.vertices) {
    sx += p.x();
    sy += p.y();
  }
  const FT nw(static_cast<double>(f.W.vertices.size()));
  const Point2 c(sx / nw, sy / nw);
  f.seeds.push_back(c);
  for (const Point2& w : f.W.vertices) f.seeds.push_back(Point2((FT(3) * c.x() + w.x()) / FT(4), (FT(3) * c.y() + w.y()) / FT(4)));
  f.seed_inside.assign(f.nv, 1);
  while (f.seed_index < f.seeds.size() && !TestSeed(f, f.seed_index)) ++f.seed_index;
  if (f.seed_index == f.seeds.size()) throw Error("exact hull: no reliable seed point on a face (degenerate input)");
}

// Phase 3: per other view, the polygon edges that may cross W (double precision, conservative);
// false when a view has none and the seed is outside it (W lies outside that view).
bool CullCandidates(FaceWork& f) {
  f.per_view.assign(f.nv, {});
  std::vector<int> stamp;
  std::vector<Eigen::Vector2d> projected;
  for (int j = 0; j < f.nv; ++j) {
    if (j == f.cand.own_view) continue;
    const ViewData& v = f.pb.views[j];
    projected.clear();
    bool in_front = true;
    for (const auto& X : f.w3) {
      const Eigen::Vector3d p = v.rotation * (X - v.center);
      if (!(p.z() > 1e-12)) in_front = false;
      projected.emplace_back(p.x() / p.z(), p.y() / p.z());
    }
    std::vector<int>& edges = f.per_view[j];
    if (in_front) {
      stamp.assign(v.edges.size(), 0);
      CullEdges(v, projected, &edges, &stamp, 1);
    } else {
      edges.resize(v.edges.size());
      for (std::size_t e = 0; e < v.edges.size(); ++e) edges[e] = static_cast<int>(e);
    }
    if (edges.empty() && !f.seed_inside[j]) return false;
  }
  return true;
}

// Phase 4: the candidate edges' cone faces lifted exactly into the face's plane (clipped to a
// rectangle around W); false when a view contributes no segment and the seed is outside it.
bool LiftSegments(FaceWork& f) {
  double wx0 = 1e300, wx1 = -1e300, wy0 = 1e300, wy1 = -1e300;
  for (const Point2& p : f.W.vertices) {
    const double x = Approx(p.x(), f.approx_tol), y = Approx(p.y(), f.approx_tol);
    wx0 = std::min(wx0, x);
    wx1 = std::max(wx1, x);
    wy0 = std::min(wy0, y);
    wy1 = std::max(wy1, y);
  }
  const double wsize = std::max({wx1 - wx0, wy1 - wy0, 1e-300});
  {
    const double m = 0.05 * wsize + 1e-9 * (1.0 + std::max({std::abs(wx0), std::abs(wx1), std::abs(wy0), std::abs(wy1)}));
    wx0 -= m;
    wx1 += m;
    wy0 -= m;
    wy1 += m;
  }
  f.outer = {DoubleLine(0, 1, -wy0, 0), DoubleLine(-1, 0, wx1, 0), DoubleLine(0, -1, wy1, 0), DoubleLine(1, 0, -wx0, 0)};
  for (int j = 0; j < f.nv; ++j) {
    bool has_segment = false;
    for (int e : f.per_view[j]) {
      if (f.pb.views[j].edge_on_hull[e]) continue;  // on W's boundary already
      std::array<Point2, 2> seg;
      const int pid = f.pb.views[j].edge_plane[e];
      if (!LiftSegment(f.pb, f.ch, f.outer, pid, &seg)) continue;
      f.curves.emplace_back(SegTraits::X_monotone_curve_2(seg[0], seg[1]), pid);
      has_segment = true;
    }
    if (j != f.cand.own_view && !has_segment && !f.seed_inside[j]) return false;
  }
  f.out.segments = f.curves.size();
  return true;
}

// No other cone's boundary crosses W: W is entirely on the hull (every seed test inside).
void EmitWholeRegion(FaceWork& f) {
  const Problem& pb = f.pb;
  std::vector<int> ids;
  const std::size_t n = f.W.edges.size();
  for (std::size_t k = 0; k < n; ++k) {
    std::vector<int> key{pb.canonical[f.cand.plane]};
    for (int label : {f.W.edges[(k + n - 1) % n].label, f.W.edges[k].label})
      if (label >= 0) key.push_back(pb.canonical[label]);
    std::sort(key.begin(), key.end());
    key.erase(std::unique(key.begin(), key.end()), key.end());
    ids.push_back(static_cast<int>(f.out.keys.size()));
    f.out.keys.push_back(std::move(key));
    f.out.positions.push_back(LiftExact(f.ch, f.W.vertices[k]));
  }
  for (std::size_t k = 1; k + 1 < n; ++k) {
    std::array<int, 3> t{ids[0], ids[k], ids[k + 1]};
    if (!f.cand.outward_positive) std::swap(t[1], t[2]);
    f.out.triangles.push_back(t);
  }
}

// Phase 5: W's edges as whole lines across the rectangle (W's corners become crossings: shared
// endpoints would force exact evaluation of deep constructions in the sweep). A W edge on
// polygon edge k of view j contains the rays of its vertices k and k+1 exactly; where a lifted
// segment of the same chain (a concave neighbour) ends on such a ray, the line is split there,
// so that the contact is a shared endpoint (one handle, "equal" by identity) instead of a
// crossing the sweep would evaluate exactly. Same arrangement.
void AddRegionBoundary(FaceWork& f) {
  const Problem& pb = f.pb;
  for (const Line2& e : f.W.edges) {
    std::array<Point2, 2> ends;
    if (!ClipLineToRect(f.ch, e, f.outer, &ends)) continue;
    const SegTraits::X_monotone_curve_2 seg(ends[0], ends[1]);
    std::vector<Point2> splits;
    if (f.ch.direct() && e.label >= 0 && pb.planes[e.label].kind == PlaneKind::kCone) {
      const PlaneDef& ed = pb.planes[e.label];
      const int n_vertices = static_cast<int>(pb.views[ed.view].directions[ed.contour].size());
      for (int vertex : {ed.edge, (ed.edge + 1) % n_vertices}) {
        const auto it = f.ch.ray_points.find(std::array<int, 3>{ed.view, ed.contour, vertex});
        if (it != f.ch.ray_points.end()) splits.push_back(it->second);
      }
    }
    if (splits.empty()) {
      f.curves.emplace_back(seg, BoundaryCode(e.label));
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
      f.curves.emplace_back(SegTraits::X_monotone_curve_2(seg.line(), chain[k], chain[k + 1]), BoundaryCode(e.label));
  }
}

// Phase 6: the cells of the arrangement inside every cone. The seed (the next reliable one when
// it falls on an edge or a vertex) is located in a cell; a breadth-first walk that never crosses
// W's boundary (curves with a negative code) flips view j's status across view j's segments.
struct InsideCells {
  std::vector<Arrangement::Face_const_handle> faces;
  std::vector<char> inside;
  std::unordered_map<const void*, int> index;
  int IndexOf(Arrangement::Face_const_handle f) const {
    const auto it = index.find(&*f);
    return it == index.end() ? -1 : it->second;
  }
};

bool ClassifyCells(FaceWork& f, const Arrangement& arr, InsideCells* cells) {
  Arrangement::Face_const_handle seed_face;
  bool located = false;
  CGAL::Arr_naive_point_location<Arrangement> locator(arr);
  for (; f.seed_index < f.seeds.size(); ++f.seed_index) {
    if (f.seed_index > 0 && !TestSeed(f, f.seed_index)) continue;
    const auto result = locator.locate(f.seeds[f.seed_index]);
    if (const auto* face = boost::get<Arrangement::Face_const_handle>(&result)) {
      seed_face = *face;
      located = true;
      break;
    }
  }
  if (!located) throw Error("exact hull: seed point of a face lies on the arrangement (degenerate input)");
  auto view_of = [&](int data) { return IsBoundaryCode(data) ? -1 : f.pb.planes[data].view; };
  std::vector<std::vector<std::uint8_t>> parity;
  std::vector<Arrangement::Face_const_handle> queue{seed_face};
  cells->index[&*seed_face] = 0;
  cells->faces.push_back(seed_face);
  parity.emplace_back(f.nv, 0);
  for (std::size_t qi = 0; qi < queue.size(); ++qi) {
    const auto F = queue[qi];
    const int fi = cells->IndexOf(F);
    auto visit_ccb = [&](Arrangement::Ccb_halfedge_const_circulator start) {
      auto h = start;
      do {
        bool boundary = false;
        for (int d : h->curve().data()) boundary |= IsBoundaryCode(d);
        const auto G = h->twin()->face();
        if (!boundary && cells->IndexOf(G) < 0) {
          std::vector<std::uint8_t> p = parity[fi];
          for (int d : h->curve().data()) {
            const int j = view_of(d);
            if (j >= 0) p[j] ^= 1;
          }
          cells->index[&*G] = static_cast<int>(cells->faces.size());
          cells->faces.push_back(G);
          parity.push_back(std::move(p));
          queue.push_back(G);
        }
      } while (++h != start);
    };
    if (F->has_outer_ccb()) visit_ccb(F->outer_ccb());
    for (auto ic = F->inner_ccbs_begin(); ic != F->inner_ccbs_end(); ++ic) visit_ccb(*ic);
  }
  cells->inside.assign(cells->faces.size(), 0);
  bool any_inside = false;
  for (std::size_t c = 0; c < cells->faces.size(); ++c) {
    bool in = !cells->faces[c]->is_unbounded();
    for (int j = 0; j < f.nv && in; ++j) {
      if (j == f.cand.own_view) continue;
      in = (f.seed_inside[j] ^ parity[c][j]) != 0;
    }
    cells->inside[c] = in;
    any_inside |= in;
  }
  return any_inside;
}

// Phase 7: the boundary of the inside cells as constraints of a triangulation (EPECK, no Steiner
// points); its odd-nesting triangles are the face's. Each vertex is named by the planes through
// it and positioned from three of them (LiftByPlanes) or from its exact chart point.
void TriangulateInsideCells(FaceWork& f, const InsideCells& cells) {
  const Problem& pb = f.pb;
  std::map<const void*, int> local;  // arrangement vertex -> local index
  std::vector<Point2> cdt_points;    // per local index: the point the triangulation gets
  auto local_vertex = [&](Arrangement::Vertex_const_handle v) {
    const auto it = local.find(&*v);
    if (it != local.end()) return it->second;
    std::vector<int> key{pb.canonical[f.cand.plane]};
    std::vector<int> through;  // planes through the vertex besides the face's
    auto h = v->incident_halfedges();
    const auto start = h;
    do {
      for (int d : h->curve().data()) {
        const int plane_id = PlaneOfCode(d);
        if (plane_id < 0) continue;
        key.push_back(pb.canonical[plane_id]);
        if (plane_id != f.cand.plane && std::find(through.begin(), through.end(), plane_id) == through.end())
          through.push_back(plane_id);
      }
    } while (++h != start);
    std::sort(key.begin(), key.end());
    key.erase(std::unique(key.begin(), key.end()), key.end());
    const int id = static_cast<int>(f.out.keys.size());
    f.out.keys.push_back(std::move(key));
    Eigen::Vector3d X;
    EK::Point_2 exact_point;
    if (f.ch.direct() && LiftByPlanes(f.ch, through, &X, &exact_point)) {
      // The triangulation gets the point with its exact value already known (collinear
      // constraint vertices along W's edges and the segments make its orientation tests exact;
      // the arrangement's own point would be a sweep crossing, evaluated exactly in mpq).
      cdt_points.push_back(Point2(Point2::Rep(exact_point)));
    } else {
      X = LiftExact(f.ch, v->point());
      cdt_points.push_back(v->point());
    }
    f.out.positions.push_back(X);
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
  for (std::size_t c = 0; c < cells.faces.size(); ++c) {
    if (!cells.inside[c]) continue;
    auto add_ccb = [&](Arrangement::Ccb_halfedge_const_circulator start) {
      auto h = start;
      do {
        const int g = cells.IndexOf(h->twin()->face());
        if (g < 0 || !cells.inside[g]) cdt.insert_constraint(cdt_handle(h->source()), cdt_handle(h->target()));
      } while (++h != start);
    };
    if (cells.faces[c]->has_outer_ccb()) add_ccb(cells.faces[c]->outer_ccb());
    for (auto ic = cells.faces[c]->inner_ccbs_begin(); ic != cells.faces[c]->inner_ccbs_end(); ++ic) add_ccb(*ic);
  }
  MarkDomains(cdt);
  for (auto fh = cdt.finite_faces_begin(); fh != cdt.finite_faces_end(); ++fh) {
    if (fh->info().nesting % 2 != 1) continue;
    std::array<int, 3> t{fh->vertex(0)->info(), fh->vertex(1)->info(), fh->vertex(2)->info()};
    if (!f.cand.outward_positive) std::swap(t[1], t[2]);
    f.out.triangles.push_back(t);
  }
}

FaceOutput ProcessFace(const Problem& pb, const Candidate& cand) {
  FaceWork f(pb, cand);
  if (!ClipFaceRegion(f)) return {};
  ChooseSeed(f);
  if (!CullCandidates(f)) return {};
  if (!LiftSegments(f)) {
    FaceOutput none;
    none.segments = f.out.segments;
    return none;
  }
  if (f.curves.empty()) {
    EmitWholeRegion(f);
    return f.out;
  }
  AddRegionBoundary(f);
  Arrangement arr;
  CGAL::insert(arr, f.curves.begin(), f.curves.end());
  InsideCells cells;
  if (ClassifyCells(f, arr, &cells)) TriangulateInsideCells(f, cells);
  return f.out;
}

}  // namespace
}  // namespace hull_detail::faces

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
  using namespace hull_detail::faces;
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
  Progress progress("exact hull: faces", candidates.size(), options.progress, "faces");
  progress.SetFirstLineAfter(1.0);
  auto run = [&](std::size_t begin, std::size_t end) {
    for (std::size_t c = begin; c < end; ++c) outputs[c] = ProcessFace(pb, candidates[c]);
    progress.Add(end - begin);
  };
  if (num_threads == 1) {
    run(0, candidates.size());
  } else {
    const int threads = num_threads > 0 ? num_threads : static_cast<int>(tbb::this_task_arena::max_concurrency());
    tbb::global_control control(tbb::global_control::max_allowed_parallelism, threads);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, candidates.size(), 8),
                      [&](const tbb::blocked_range<std::size_t>& r) { run(r.begin(), r.end()); });
  }
  progress.Done();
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

