// Exact visual hull, per-face algorithm: building the problem (views, planes, culling grids,
// convex-hull planes, exact plane coefficients). See faces_problem.h.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cmath>

#include "faces_problem.h"

namespace fvg::hull_detail::faces {
namespace {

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

}  // namespace

const Eigen::Vector3d& DirectionAt(const ViewData& v, int contour, int k) {
  const auto& d = v.directions[contour];
  const int n = static_cast<int>(d.size());
  return d[((k % n) + n) % n];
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
  // Exact plane coefficients (PlaneOf, WedgePlanesOf) and their double approximations.
  {
    const int np = static_cast<int>(pb.planes.size());
    pb.aux_base = np;
    pb.zplanes.resize(3 * static_cast<std::size_t>(np));
    pb.dplanes.resize(static_cast<std::size_t>(np));
    for (int id = 0; id < np; ++id) {
      pb.zplanes[id] = PlaneOf<Zf>(pb, id);
      if (pb.planes[id].kind == PlaneKind::kCone) {
        const auto w = WedgePlanesOf<Zf>(pb, id);
        pb.zplanes[np + 2 * id] = w[0];      // (X - C).ga = alpha |n|^2
        pb.zplanes[np + 2 * id + 1] = w[1];  // (X - C).gb = beta |n|^2
      }
      const Problem::ZPlane& z = pb.zplanes[id];
      pb.dplanes[id] = {z.n[0].to_double(), z.n[1].to_double(), z.n[2].to_double(), z.h.to_double()};
    }
  }
  return pb;
}

}  // namespace fvg::hull_detail::faces
