#pragma once
// Private header of libs/hull: the per-face algorithm's exact 2D geometry in a face's plane
// (exact_hull_faces_points.cpp): charts, chart lines restricted from the problem's planes, the
// face region W as a convex polygon, lifted segments, and exact points that evaluate directly
// from the input doubles ("direct exact points", docs/exact-hull.md) instead of through CGAL's
// lazy construction DAGs.
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Interval_nt.h>

#include <Eigen/Core>
#include <array>
#include <map>
#include <vector>

#include "faces_problem.h"

namespace fvg::hull_detail::faces {

using K = CGAL::Exact_predicates_exact_constructions_kernel;
using FT = K::FT;
using Point2 = K::Point_2;
using AK = K::Approximate_kernel;  // interval points
using EK = K::Exact_kernel;        // rational points (mpq)
using EQ = EK::FT;
using IA = CGAL::Interval_nt<false>;  // callers of interval code hold a rounding guard

// One and the same lazy point (shared representation). Not CGAL::identical: for a Point_2 the
// generic template identical(const T&, const T&) is chosen, which compares object addresses.
inline bool SameHandle(const Point2& p, const Point2& q) {
  return static_cast<const CGAL::Handle&>(p).identical(static_cast<const CGAL::Handle&>(q));
}

// Exact plane n.X + h = 0 (orientation as in plane_formulas.h).
using ExactPlane = PlaneCoefficients<FT>;
ExactPlane MakeExactPlane(const Problem& pb, int id);

// Double approximation without forcing exact evaluation (CGAL::to_double may compute exactly):
// the interval's midpoint when its width is below 1e-11 relative or `abs_tol`, else the exact
// value (see the definition).
double Approx(const FT& x, double abs_tol = 0.0);


// 2D chart of a plane: drop the dominant axis, keep (a0, a1) so that counter-clockwise in the
// chart is counter-clockwise seen from the side the normal points to.
struct Chart {
  ExactPlane plane;
  int drop = 2, a0 = 0, a1 = 1;
  int sign = 1;  // sign of n[drop]
  Eigen::Vector3d n_dbl;
  double h_dbl = 0.0;
  // Direct exact points (Problem::direct_points): the problem, this chart's plane id, the
  // shared ray points of this face (one handle per polygon vertex, see LiftSegment) and the
  // plane's rational coefficients for LiftExact.
  const Problem* pb = nullptr;
  int plane_id = -1;
  mutable std::map<std::array<int, 3>, Point2> ray_points;
  mutable std::vector<EQ> plane_q;
  bool direct() const { return pb != nullptr && pb->direct_points; }
};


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


struct IntervalLine {
  IA a, b, c;
};


// Convex polygon as its edge lines in counter-clockwise order; vertex k = edge(k-1) x edge(k).
struct ConvexPolygon {
  std::vector<Line2> edges;
  std::vector<Point2> vertices;
  const Chart* chart = nullptr;
  void UpdateVertices();  // vertex k = edge(k - 1) x edge(k)
  bool empty() const { return edges.size() < 3; }
};

Chart MakeChart(const ExactPlane& plane, const Problem* pb = nullptr, int plane_id = -1);
// The exact point of the chart's plane above p, rounded to doubles (identifies hull vertices).
Eigen::Vector3d LiftExact(const Chart& c, const Point2& p);
// The exact intersection of the chart's plane with two of `planes` (ids into Problem::zplanes)
// that are independent of it, rounded like LiftExact; false when there are no such two.
bool LiftByPlanes(const Chart& c, const std::vector<int>& planes, Eigen::Vector3d* X, EK::Point_2* chart_point);
Eigen::Vector3d Lift(const Chart& c, double x, double y);
// A chart line with double coefficients (exactly representable).
Line2 DoubleLine(double a, double b, double c, int label);
// Restriction of the 3D affine function m.X + m0 to the chart, scaled by |n[drop]| > 0.
Line2 Restrict(const Chart& ch, const std::array<FT, 3>& m, const FT& m0, int label, int zplane);
Line2 Negated(Line2 l);
Point2 Intersect(const Line2& p, const Line2& q);
// Intersection of two chart lines: a direct exact point when the chart allows it.
Point2 Meet(const Chart& ch, const Line2& p, const Line2& q);

// Arrangement curve data: plane id (>= 0) for lifted segments, -(label + 1) for the boundary of
// W, kFakeCode for W edges on fake hull planes.
inline int BoundaryCode(int label) { return label >= 0 ? -label - 1 : kFakeCode; }
inline bool IsBoundaryCode(int d) { return d < 0; }
inline int PlaneOfCode(int d) { return d >= 0 ? d : (d == kFakeCode ? -1 : -d - 1); }

// Keeps the part of the polygon with clip >= 0.
void Clip(ConvexPolygon* poly, const Line2& clip);
// Segment of cone face `plane` in the chart, clipped to the rectangle `outer` and to its wedge;
// false when empty.
bool LiftSegment(const Problem& pb, const Chart& ch, const std::vector<Line2>& outer, int plane, std::array<Point2, 2>* seg);
// The line L clipped to the rectangle `outer`; false when it misses it.
bool ClipLineToRect(const Chart& ch, const Line2& L, const std::vector<Line2>& outer, std::array<Point2, 2>* seg);

}  // namespace fvg::hull_detail::faces
