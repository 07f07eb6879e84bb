// Triangulation of planar hull faces (see face_triangulation.h): convex faces as fans, simple
// polygons by ear clipping, faces with holes by a constrained Delaunay triangulation with
// nesting levels; orientation tests exact on the rounded doubles (CGAL EPICK).
#include "face_triangulation.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "mark_domains.h"

namespace fvg::hull_detail {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_2;
using CDT = NestingCdt<K>;

// Above this many vertices a simple polygon goes to the triangulation (ear clipping is
// quadratic to cubic).
constexpr std::size_t kMaxEarClipping = 48;

struct Chart {
  int a0 = 0, a1 = 1;
  explicit Chart(const Eigen::Vector3d& normal) {
    int drop = 0;
    normal.cwiseAbs().maxCoeff(&drop);
    a0 = (drop + 1) % 3;
    a1 = (drop + 2) % 3;
    if (normal[drop] < 0.0) std::swap(a0, a1);  // counter-clockwise seen from `normal`
  }
  Point operator()(const Eigen::Vector3d& x) const { return Point(x[a0], x[a1]); }
};

CGAL::Orientation Orient(const Point& p, const Point& q, const Point& r) { return CGAL::orientation(p, q, r); }

// Ear clipping of one polygon (counter-clockwise, possibly with repeated vertices where holes
// were bridged). Always emits n - 2 triangles; false when some ear was not geometrically valid.
bool EarClip(const std::vector<int>& polygon, const std::vector<Point>& pts, std::vector<std::array<int, 3>>* out) {
  const std::size_t n = polygon.size();
  if (n < 3) return n == 0;
  std::vector<int> prev(n), next(n);
  for (std::size_t k = 0; k < n; ++k) {
    prev[k] = static_cast<int>((k + n - 1) % n);
    next[k] = static_cast<int>((k + 1) % n);
  }
  auto P = [&](int k) -> const Point& { return pts[polygon[k]]; };
  auto is_ear = [&](int k, bool strict) {
    const int a = prev[k], c = next[k];
    const CGAL::Orientation o = Orient(P(a), P(k), P(c));
    if (o == CGAL::RIGHT_TURN || (strict && o == CGAL::COLLINEAR)) return false;
    for (int r = next[c]; r != a; r = next[r]) {
      if (polygon[r] == polygon[a] || polygon[r] == polygon[k] || polygon[r] == polygon[c]) continue;
      const CGAL::Orientation o1 = Orient(P(a), P(k), P(r)), o2 = Orient(P(k), P(c), P(r)), o3 = Orient(P(c), P(a), P(r));
      if (o1 != CGAL::RIGHT_TURN && o2 != CGAL::RIGHT_TURN && o3 != CGAL::RIGHT_TURN) return false;  // inside or on
    }
    return true;
  };
  bool valid = true;
  std::size_t remaining = n;
  int k = 0;
  while (remaining > 3) {
    int ear = -1;
    for (int pass = 0; pass < 2 && ear < 0; ++pass) {
      int r = k;
      for (std::size_t step = 0; step < remaining; ++step, r = next[r])
        if (is_ear(r, pass == 0)) {
          ear = r;
          break;
        }
    }
    if (ear < 0) {
      valid = false;
      ear = k;  // no geometric ear (degenerate rounded polygon): clip anyway, still a triangulated disk
    }
    out->push_back({polygon[prev[ear]], polygon[ear], polygon[next[ear]]});
    next[prev[ear]] = next[ear];
    prev[next[ear]] = prev[ear];
    k = next[ear];
    --remaining;
  }
  out->push_back({polygon[prev[k]], polygon[k], polygon[next[k]]});
  return valid;
}

bool IsConvex(const std::vector<int>& cycle, const std::vector<Point>& pts) {
  const std::size_t n = cycle.size();
  for (std::size_t k = 0; k < n; ++k)
    if (Orient(pts[cycle[(k + n - 1) % n]], pts[cycle[k]], pts[cycle[(k + 1) % n]]) != CGAL::LEFT_TURN) return false;
  return true;
}

double SignedArea(const std::vector<int>& cycle, const std::vector<Point>& pts) {
  double a = 0.0;
  const std::size_t n = cycle.size();
  for (std::size_t k = 0; k < n; ++k) {
    const Point& p = pts[cycle[k]];
    const Point& q = pts[cycle[(k + 1) % n]];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * a;
}

// Constrained triangulation with nesting levels; false when the rounded cycles are not a valid
// input (coincident vertices, constraints that cross or pass through other vertices).
bool TriangulateWithCdt(const std::vector<std::vector<int>>& cycles, const std::vector<Point>& pts,
                        std::vector<std::array<int, 3>>* out) {
  CDT cdt;
  std::map<int, CDT::Vertex_handle> handle;
  std::size_t distinct = 0;
  for (const auto& cycle : cycles)
    for (int v : cycle) {
      if (handle.count(v)) continue;
      ++distinct;
      CDT::Vertex_handle h = cdt.insert(pts[v]);
      h->info() = v + 1;
      handle.emplace(v, h);
    }
  if (cdt.number_of_vertices() != distinct) return false;
  for (const auto& cycle : cycles)
    for (std::size_t k = 0; k < cycle.size(); ++k) cdt.insert_constraint(handle[cycle[k]], handle[cycle[(k + 1) % cycle.size()]]);
  if (cdt.number_of_vertices() != distinct) return false;  // crossing constraints made new vertices
  for (const auto& cycle : cycles)
    for (std::size_t k = 0; k < cycle.size(); ++k)
      if (!cdt.is_edge(handle[cycle[k]], handle[cycle[(k + 1) % cycle.size()]])) return false;
  MarkDomains(cdt);
  const std::size_t before = out->size();
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (f->info().nesting % 2 != 1) continue;
    out->push_back({f->vertex(0)->info() - 1, f->vertex(1)->info() - 1, f->vertex(2)->info() - 1});
  }
  // Every cycle edge is a triangulation edge between an odd and an even level: used once.
  return out->size() > before;
}

// A single cycle: fan when convex, ear clipping when small, the triangulation otherwise; where
// none is valid, split the cycle at a pinch (a vertex at an edge it is not adjacent to, as
// infinitesimal faces of the perturbed configuration have) and triangulate the two parts.
bool TriangulateCycle(const std::vector<int>& cycle, const std::vector<Point>& pts, double tol, int depth,
                      std::vector<std::array<int, 3>>* out) {
  auto all_left = [&](const std::vector<std::array<int, 3>>& t) {
    for (const auto& tri : t)
      if (Orient(pts[tri[0]], pts[tri[1]], pts[tri[2]]) == CGAL::RIGHT_TURN) return false;
    return true;
  };
  const std::size_t n = cycle.size();
  if (n == 3) {
    out->push_back({cycle[0], cycle[1], cycle[2]});
    return Orient(pts[cycle[0]], pts[cycle[1]], pts[cycle[2]]) != CGAL::RIGHT_TURN;
  }
  std::vector<std::array<int, 3>> t;
  if (IsConvex(cycle, pts)) {
    for (std::size_t k = 1; k + 1 < n; ++k) out->push_back({cycle[0], cycle[k], cycle[k + 1]});
    return true;
  }
  if (n <= kMaxEarClipping && EarClip(cycle, pts, &t) && all_left(t)) {
    out->insert(out->end(), t.begin(), t.end());
    return true;
  }
  t.clear();
  if (TriangulateWithCdt({cycle}, pts, &t) && all_left(t)) {
    out->insert(out->end(), t.begin(), t.end());
    return true;
  }
  if (depth < 16) {
    for (std::size_t i = 0; i < n; ++i) {
      const Point& u = pts[cycle[i]];
      const Point& v = pts[cycle[(i + 1) % n]];
      const K::Segment_2 seg(u, v);
      for (std::size_t off = 3; off + 1 < n; ++off) {
        const std::size_t j = (i + off) % n;  // not adjacent to the edge (i, i + 1)
        if (CGAL::squared_distance(pts[cycle[j]], seg) > tol * tol) continue;
        // A = cycle[j .. i] (closing edge U -> W), B = cycle[i + 1 .. j] (closing W -> V), and the
        // zero-area triangle (U, V, W) that restores the edge U -> V.
        std::vector<int> a, b;
        for (std::size_t k = j;; k = (k + 1) % n) {
          a.push_back(cycle[k]);
          if (k == i) break;
        }
        for (std::size_t k = (i + 1) % n;; k = (k + 1) % n) {
          b.push_back(cycle[k]);
          if (k == j) break;
        }
        std::vector<std::array<int, 3>> parts;
        bool valid = TriangulateCycle(a, pts, tol, depth + 1, &parts);
        valid = TriangulateCycle(b, pts, tol, depth + 1, &parts) && valid;
        parts.push_back({cycle[i], cycle[(i + 1) % n], cycle[j]});
        out->insert(out->end(), parts.begin(), parts.end());
        return valid;
      }
    }
  }
  t.clear();
  EarClip(cycle, pts, &t);
  out->insert(out->end(), t.begin(), t.end());
  return false;
}

// Faces with holes whose rounded positions a triangulation cannot take (cycles that touch,
// as they do at infinitesimal features of the perturbed configuration): every hole is spliced
// into the outer cycle closest to it at its closest pair of vertices (a bridge, both ways), and
// each outer cycle is triangulated as one polygon.
bool BridgeAndTriangulate(const std::vector<std::vector<int>>& cycles, const std::vector<Point>& pts, double tol,
                          std::vector<std::array<int, 3>>* out) {
  std::vector<std::vector<int>> outers;
  std::vector<const std::vector<int>*> holes;
  for (const auto& c : cycles) {
    if (SignedArea(c, pts) >= 0.0)
      outers.push_back(c);
    else
      holes.push_back(&c);
  }
  if (outers.empty()) return false;
  for (const std::vector<int>* h : holes) {
    std::size_t best_o = 0, best_k = 0, best_m = 0;
    double best = 1e300;
    for (std::size_t o = 0; o < outers.size(); ++o)
      for (std::size_t k = 0; k < outers[o].size(); ++k)
        for (std::size_t m = 0; m < h->size(); ++m) {
          const double d = CGAL::squared_distance(pts[outers[o][k]], pts[(*h)[m]]);
          if (d < best) {
            best = d;
            best_o = o;
            best_k = k;
            best_m = m;
          }
        }
    std::vector<int>& outer = outers[best_o];
    std::vector<int> spliced(outer.begin(), outer.begin() + best_k + 1);
    for (std::size_t k = 0; k <= h->size(); ++k) spliced.push_back((*h)[(best_m + k) % h->size()]);
    spliced.insert(spliced.end(), outer.begin() + best_k, outer.end());
    outer = std::move(spliced);
  }
  bool valid = true;
  for (const auto& o : outers) valid = TriangulateCycle(o, pts, tol, 0, out) && valid;
  return valid;
}

}  // namespace

bool TriangulateFace(const std::vector<std::vector<int>>& cycles, const std::vector<Eigen::Vector3d>& positions,
                     const Eigen::Vector3d& normal, std::vector<std::array<int, 3>>* triangles) {
  if (cycles.size() == 1 && cycles[0].size() == 3) {
    triangles->push_back({cycles[0][0], cycles[0][1], cycles[0][2]});
    return true;
  }
  // Local indices: the face's vertices only. Consecutive vertices at (numerically) the same
  // place -- distinct vertices of the perturbed configuration at one exact point -- are left
  // out of the polygon that is triangulated and put back as zero-area triangles afterwards.
  const Chart chart(normal);
  std::vector<Point> pts;
  std::vector<int> global;
  std::vector<std::vector<int>> local;
  std::map<int, int> index;
  struct Skipped {
    int before, vertex, after;  // local ids: the kept vertices around the skipped one
  };
  std::vector<Skipped> skipped;
  double scale = 0.0;
  for (const auto& c : cycles)
    for (int v : c) scale = std::max(scale, positions[v].cwiseAbs().maxCoeff());
  const double tol = 1e-12 * std::max(scale, 1e-300);
  for (const auto& c : cycles) {
    std::vector<int> ids;
    for (int v : c) {
      const auto [it, inserted] = index.emplace(v, static_cast<int>(pts.size()));
      if (inserted) {
        pts.push_back(chart(positions[v]));
        global.push_back(v);
      }
      ids.push_back(it->second);
    }
    auto close = [&](int a, int b) {
      return std::abs(pts[a].x() - pts[b].x()) <= tol && std::abs(pts[a].y() - pts[b].y()) <= tol;
    };
    // Keep a vertex unless it is at the place of the last kept one (and of the first, at the end).
    std::vector<int> kept;
    std::vector<std::vector<int>> dropped_after;  // per kept vertex: the vertices dropped after it
    for (int id : ids) {
      if (!kept.empty() && close(kept.back(), id)) {
        dropped_after.back().push_back(id);
        continue;
      }
      kept.push_back(id);
      dropped_after.emplace_back();
    }
    while (kept.size() > 1 && close(kept.back(), kept.front())) {
      // The last kept vertex coincides with the first: drop it too (after the one before it).
      std::vector<int> tail{kept.back()};
      tail.insert(tail.end(), dropped_after.back().begin(), dropped_after.back().end());
      kept.pop_back();
      dropped_after.pop_back();
      dropped_after.back().insert(dropped_after.back().end(), tail.begin(), tail.end());
    }
    if (kept.size() < 3) {
      // A cycle of zero area: a fan of zero-area triangles (still every edge once).
      for (std::size_t k = 1; k + 1 < ids.size(); ++k) triangles->push_back({global[ids[0]], global[ids[k]], global[ids[k + 1]]});
      continue;
    }
    for (std::size_t k = 0; k < kept.size(); ++k) {
      int before = kept[k];
      const int after = kept[(k + 1) % kept.size()];
      for (int d : dropped_after[k]) {
        skipped.push_back({before, d, after});
        before = d;
      }
    }
    local.push_back(std::move(kept));
  }
  if (local.empty()) return false;
  auto all_left = [&](const std::vector<std::array<int, 3>>& t) {
    for (const auto& tri : t)
      if (Orient(pts[tri[0]], pts[tri[1]], pts[tri[2]]) == CGAL::RIGHT_TURN) return false;
    return true;
  };
  std::vector<std::array<int, 3>> t;
  bool valid = false;
  if (local.size() == 1) {
    valid = TriangulateCycle(local[0], pts, tol, 0, &t);
  } else {
    valid = TriangulateWithCdt(local, pts, &t) && all_left(t);
    if (!valid) {
      t.clear();
      valid = BridgeAndTriangulate(local, pts, tol, &t);
    }
  }
  // Put the skipped vertices back: the triangle on the edge before -> after splits in two.
  for (const Skipped& sk : skipped) {
    bool done = false;
    for (std::size_t i = 0; i < t.size() && !done; ++i)
      for (int k = 0; k < 3 && !done; ++k)
        if (t[i][k] == sk.before && t[i][(k + 1) % 3] == sk.after) {
          const int opposite = t[i][(k + 2) % 3];
          t[i] = {sk.before, sk.vertex, opposite};
          t.push_back({sk.vertex, sk.after, opposite});
          done = true;
        }
    if (!done) valid = false;
  }
  for (const auto& tri : t) triangles->push_back({global[tri[0]], global[tri[1]], global[tri[2]]});
  return valid;
}

}  // namespace fvg::hull_detail
