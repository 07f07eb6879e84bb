#include "fvg/hull/polygons.h"

// Only this translation unit sees CGAL's 2D constrained triangulation (light headers, EPICK).
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Constrained_triangulation_plus_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polyline_simplification_2/simplify.h>

#include <algorithm>
#include <array>

#include "fvg/core/error.h"

namespace fvg {

double SignedArea(const std::vector<Eigen::Vector2d>& polygon) {
  double twice = 0.0;
  for (std::size_t k = 0, n = polygon.size(); k < n; ++k) {
    const Eigen::Vector2d& a = polygon[k];
    const Eigen::Vector2d& b = polygon[(k + 1) % n];
    twice += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * twice;
}

std::size_t ViewPolygons::NumEdges() const {
  std::size_t n = 0;
  for (const HullPolygon& p : polygons) n += p.points.size();
  return n;
}

bool ViewPolygons::Contains(const Eigen::Vector3d& point_world) const {
  const Eigen::Vector3d p = camera.cam_from_world * point_world;
  if (!(p.z() > 0.0)) return false;
  const CameraIntrinsics& k = camera.intrinsics;
  const double x = k.fx * p.x() / p.z() + k.cx;
  const double y = k.fy * p.y() / p.z() + k.cy;
  bool odd = false;
  for (const HullPolygon& poly : polygons) {
    const std::size_t n = poly.points.size();
    for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
      const Eigen::Vector2d& a = poly.points[i];
      const Eigen::Vector2d& b = poly.points[j];
      if ((a.y() > y) != (b.y() > y) && x < (b.x() - a.x()) * (y - a.y()) / (b.y() - a.y()) + a.x())
        odd = !odd;
    }
  }
  return odd != inverted;
}

bool SilhouettePolygonOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(simplify_px >= 0.0 && simplify_px <= 5.0)) return fail("simplify_px must be in [0, 5]");
  if (!(min_area_px >= 0.0)) return fail("min_area_px must be >= 0");
  if (!(perturb_px >= 0.0 && perturb_px <= 1e-3)) return fail("perturb_px must be in [0, 1e-3]");
  return true;
}

namespace {

// Iso-0.5 contours of the bilinear interpolation of a 0/1 grid (marching squares). `region`
// (CV_8U, 0/1) must be 0 on its outermost ring, so every contour is closed. On a cell edge
// between a 1 and a 0 the bilinear field is linear and crosses 0.5 at the edge's midpoint; the
// contour joins these midpoints by one straight segment per cell, i.e. it is the chord of the
// hyperbola the exact level line follows in the cell. Saddle cells (diagonal 1s, where the
// exact level set is a cross through the cell centre) are resolved by `connect_at_saddles`:
// true keeps the 1s connected through the centre, false separates them. Every midpoint has one
// incoming and one outgoing segment, so the contours are simple, pairwise disjoint closed
// polylines. Each is oriented with the 1s on its left (positive SignedArea for an outer
// boundary, negative for a hole). Coordinates are grid indices (x = column, y = row).
std::vector<std::vector<Eigen::Vector2d>> TraceIsoContours(const cv::Mat& region, bool connect_at_saddles) {
  const int w = region.cols, h = region.rows;
  // Vertex id: 2 * (y * w + x) for the horizontal cell edge (x, y)-(x + 1, y), + 1 for the
  // vertical one (x, y)-(x, y + 1).
  std::vector<int> next(static_cast<std::size_t>(2) * w * h, -1);
  for (int y = 0; y + 1 < h; ++y) {
    const std::uint8_t* row0 = region.ptr<std::uint8_t>(y);
    const std::uint8_t* row1 = region.ptr<std::uint8_t>(y + 1);
    for (int x = 0; x + 1 < w; ++x) {
      // Corners counter-clockwise (positive SignedArea order), edge k from corner k to k + 1.
      const std::array<int, 4> c = {row0[x] != 0, row0[x + 1] != 0, row1[x + 1] != 0, row1[x] != 0};
      const int sum = c[0] + c[1] + c[2] + c[3];
      if (sum == 0 || sum == 4) continue;
      const std::array<int, 4> id = {2 * (y * w + x), 2 * (y * w + x + 1) + 1, 2 * ((y + 1) * w + x),
                                     2 * (y * w + x) + 1};
      // Walking counter-clockwise around the cell, the region is on the left of a segment that
      // starts on an edge leaving a 1 (1 -> 0) and ends on an edge entering one (0 -> 1).
      const bool saddle = sum == 2 && c[0] == c[2];
      for (int k = 0; k < 4; ++k) {
        if (!(c[k] == 1 && c[(k + 1) % 4] == 0)) continue;
        int m;
        if (saddle) {
          m = connect_at_saddles ? (k + 1) % 4 : (k + 3) % 4;
        } else {
          m = 0;
          while (!(c[m] == 0 && c[(m + 1) % 4] == 1)) ++m;
        }
        next[id[k]] = id[m];
      }
    }
  }
  std::vector<std::vector<Eigen::Vector2d>> contours;
  for (std::size_t start = 0; start < next.size(); ++start) {
    if (next[start] < 0) continue;
    std::vector<Eigen::Vector2d> contour;
    for (int v = static_cast<int>(start); next[v] >= 0;) {
      const int cell = v / 2;
      const double x = cell % w, y = cell / w;
      contour.emplace_back((v & 1) ? Eigen::Vector2d(x, y + 0.5) : Eigen::Vector2d(x + 0.5, y));
      const int n = next[v];
      next[v] = -1;  // visited
      v = n;
    }
    contours.push_back(std::move(contour));
  }
  return contours;
}

// Padding of the background grid under the inside policies, mapped back to image coordinates
// (t = pixel coordinate along one axis, image pixels 0..n-1): the replicated ring sits at t = -1
// and n, the 0 ring at t = -2 and n + 1. Each padding cell ([-2, -1], [-1, 0] and their mirror
// images) is mapped affinely, so straight segments inside a cell stay straight and the contours
// stay simple and disjoint, such that the contour between the two rings (t = -1.5) lies exactly
// 1/8 px beyond the image edge (-0.625; the edge is at -0.5).
double MapPadded(double t, int n) {
  const auto map_low = [](double s) {  // s <= 0, measured outward from the first pixel centre
    return s >= -1.0 ? 0.5625 * s : -0.5625 + 0.125 * (s + 1.0);
  };
  if (t < 0.0) return map_low(t);
  if (t > n - 1) return (n - 1) - map_low((n - 1) - t);
  return t;
}

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using SimplifierVb = CGAL::Polyline_simplification_2::Vertex_base_2<Kernel>;
using SimplifierFb = CGAL::Constrained_triangulation_face_base_2<Kernel>;
using SimplifierTds = CGAL::Triangulation_data_structure_2<SimplifierVb, SimplifierFb>;
using SimplifierCdt = CGAL::Constrained_Delaunay_triangulation_2<Kernel, SimplifierTds, CGAL::Exact_predicates_tag>;
using SimplifierCt = CGAL::Constrained_triangulation_plus_2<SimplifierCdt>;

// True when the polygons are simple and pairwise disjoint: their constrained triangulation
// (exact predicates) has exactly their vertices and their edges as constraints; a crossing
// adds a vertex, a vertex on another edge or two overlapping edges split a constraint, and two
// equal vertices merge.
bool SimpleAndDisjoint(const std::vector<HullPolygon>& polygons) {
  SimplifierCt ct;
  std::vector<SimplifierCt::Point> points;
  std::size_t n = 0;
  for (const HullPolygon& p : polygons) {
    points.clear();
    for (const Eigen::Vector2d& q : p.points) points.emplace_back(q.x(), q.y());
    ct.insert_constraint(points.begin(), points.end(), /*close=*/true);
    n += p.points.size();
  }
  return ct.number_of_vertices() == n &&
         static_cast<std::size_t>(std::distance(ct.subconstraints_begin(), ct.subconstraints_end())) == n;
}

// Deterministic offsets in [-amplitude, amplitude] (splitmix64), the same for the same mask.
std::vector<HullPolygon> Perturbed(const std::vector<HullPolygon>& polygons, double amplitude) {
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  auto uniform = [&state]() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-53 * 2.0 - 1.0;
  };
  std::vector<HullPolygon> out = polygons;
  for (HullPolygon& p : out)
    for (Eigen::Vector2d& q : p.points) {
      q.x() += amplitude * uniform();
      q.y() += amplitude * uniform();
    }
  return out;
}

}  // namespace

ViewPolygons PolygonsFromMask(const Camera& camera, const cv::Mat& mask,
                              const SilhouettePolygonOptions& options) {
  std::string why;
  Require(options.Check(&why), "silhouette polygon options: ", why);
  Require(!mask.empty() && mask.type() == CV_8UC1, "PolygonsFromMask: mask must be CV_8UC1");
  Require(mask.cols == camera.intrinsics.width && mask.rows == camera.intrinsics.height,
          "PolygonsFromMask: mask size " + std::to_string(mask.cols) + "x" + std::to_string(mask.rows) +
              " differs from the camera's " + std::to_string(camera.intrinsics.width) + "x" +
              std::to_string(camera.intrinsics.height));
  const bool inverted = options.outside_image != OutsideImagePolicy::kOutside;

  cv::Mat binary = mask != 0;  // 0 / 255
  const bool touches_border = cv::countNonZero(binary.row(0)) > 0 || cv::countNonZero(binary.row(binary.rows - 1)) > 0 ||
                              cv::countNonZero(binary.col(0)) > 0 || cv::countNonZero(binary.col(binary.cols - 1)) > 0;
  // The traced region (1s): the object, or under the inside policies the background. Either
  // way the object stays connected through saddle cells, so both policies trace the same line.
  cv::Mat region = inverted ? (binary == 0) : binary;
  region = region / 255;
  int pad = 1;
  if (inverted) {
    // Background replicated one pixel beyond the border, then a 0 ring: background touching the
    // border ends 1/8 px beyond it (MapPadded), and where the object touches the border the
    // region simply goes on outside the image. (A constant background ring would make a
    // zero-width background strip there: two contours along the same row, two coplanar cone
    // faces of opposite orientation.)
    pad = 2;
    cv::copyMakeBorder(region, region, 1, 1, 1, 1, cv::BORDER_REPLICATE);
  }
  cv::copyMakeBorder(region, region, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  std::vector<std::vector<Eigen::Vector2d>> contours = TraceIsoContours(region, /*connect_at_saddles=*/!inverted);

  const CameraIntrinsics& k = camera.intrinsics;
  const bool distorted = k.HasDistortion();
  struct Contour {
    SimplifierCt::Constraint_id id;
    bool is_hole;
  };
  SimplifierCt ct;
  std::vector<Contour> kept;
  std::vector<SimplifierCt::Point> points;
  for (std::vector<Eigen::Vector2d>& contour : contours) {
    for (Eigen::Vector2d& q : contour) {
      q -= Eigen::Vector2d(pad, pad);
      if (inverted) q = Eigen::Vector2d(MapPadded(q.x(), k.width), MapPadded(q.y(), k.height));
      // Undistorted before simplification, so that the simplified polygons (straight in the
      // ideal image) are the ones whose topology is checked.
      if (distorted) {
        const Eigen::Vector2d n = k.NormalizedFromImage(q);
        q = Eigen::Vector2d(k.fx * n.x() + k.cx, k.fy * n.y() + k.cy);
      }
    }
    const double area = SignedArea(contour);
    if (contour.size() < 3 || area == 0.0 || std::abs(area) < options.min_area_px) continue;
    // The first vertex of a closed constraint is never removed by the simplifier: start at the
    // lexicographically smallest vertex, a corner of the contour (never inside a straight run).
    std::rotate(contour.begin(),
                std::min_element(contour.begin(), contour.end(),
                                 [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
                                   return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
                                 }),
                contour.end());
    // Vertices exactly between their neighbours (straight runs of midpoints) are dropped before
    // the triangulation: the simplifier would remove them at no cost, and the chord is the same
    // point set.
    points.clear();
    for (std::size_t i = 0, n = contour.size(); i < n; ++i) {
      const SimplifierCt::Point q(contour[i].x(), contour[i].y());
      const Eigen::Vector2d& r = contour[(i + 1) % n];
      if (!points.empty() && CGAL::orientation(points.back(), q, SimplifierCt::Point(r.x(), r.y())) == CGAL::COLLINEAR)
        continue;
      points.push_back(q);
    }
    // The region is on the left: outer boundaries have positive area, holes negative.
    kept.push_back({ct.insert_constraint(points.begin(), points.end(), /*close=*/true), area < 0.0});
  }
  // Topology-preserving simplification of all contours of the view together: a vertex is removed
  // only when the new edge leaves every other constraint strictly on one side (CGAL checks the
  // triangulation around it with exact predicates), so no simplified edge crosses or touches
  // another contour or another part of its own. Squared_distance_cost measures the distance of
  // every original vertex the new edge replaces, so each polygon stays within simplify_px of
  // its unsimplified contour (both ways: the replaced chain runs from one end of the edge to
  // the other).
  // One contour after the other, in tracing order: simplifying all constraints in one call
  // breaks cost ties in the order of the constraints' addresses (CGAL keeps them in a set of
  // pointers), so the same mask gave slightly different polygons from one call to the next.
  if (options.simplify_px > 0.0) {
    namespace PS = CGAL::Polyline_simplification_2;
    for (const Contour& c : kept)
      PS::simplify(ct, c.id, PS::Squared_distance_cost(),
                   PS::Stop_above_cost_threshold(options.simplify_px * options.simplify_px));
  }

  ViewPolygons out;
  out.camera = camera;
  out.inverted = inverted;
  out.touches_border = touches_border;
  for (const Contour& c : kept) {
    HullPolygon poly;
    poly.is_hole = c.is_hole;
    for (auto v = ct.vertices_in_constraint_begin(c.id); v != ct.vertices_in_constraint_end(c.id); ++v)
      poly.points.emplace_back((*v)->point().x(), (*v)->point().y());
    poly.points.pop_back();  // the closing vertex repeats the first
    if (poly.points.size() < 3) continue;
    const double area = SignedArea(poly.points);
    if (area == 0.0) continue;
    // Outer boundaries counter-clockwise (positive area), holes clockwise: region on the left.
    if ((area > 0.0) == poly.is_hole) std::reverse(poly.points.begin(), poly.points.end());
    out.polygons.push_back(std::move(poly));
  }
  // General position (see the header): the vertices lie on a half-pixel lattice, where edges of
  // different contours (and of different views) are often exactly collinear or meet exactly.
  // Offsets of at most perturb_px are kept only when the polygons stay simple and disjoint
  // (else a ten times smaller amplitude is tried, down to 1/1000 of it, else none).
  for (double amplitude = options.perturb_px; amplitude >= 1e-3 * options.perturb_px && amplitude > 0.0;
       amplitude *= 0.1) {
    std::vector<HullPolygon> moved = Perturbed(out.polygons, amplitude);
    if (SimpleAndDisjoint(moved)) {
      out.polygons = std::move(moved);
      break;
    }
  }
  return out;
}

}  // namespace fvg
