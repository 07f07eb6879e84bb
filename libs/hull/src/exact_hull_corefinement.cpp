// Exact visual hull, slow reference: chained CGAL corefinement of closed cone polyhedra.
// The only translation unit with CGAL Polygon_mesh_processing corefinement (compiles slowly).
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/clip.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <list>
#include <numeric>

#include "fvg/core/error.h"
#include "fvg/core/progress.h"
#include "fvg/hull/exact_hull.h"
#include "mark_domains.h"
#include "plane_formulas.h"

namespace fvg {
namespace {

namespace PMP = CGAL::Polygon_mesh_processing;
// Exact constructions for the mesh: chaining corefinements with EPICK rounds every new
// intersection point, the rounded intermediate mesh can self-intersect or get (near-)degenerate
// coplanar faces, and the next corefinement then crashes (segfaults in CGAL's coplanar-face and
// constrained-triangulation code were the cause of the disabled tests). CGAL only guarantees a
// valid chained result with an exact-constructions kernel. The cap triangulation needs no
// constructions: EPICK.
using K = CGAL::Exact_predicates_exact_constructions_kernel;
using CK = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = K::Point_3;
using Mesh = CGAL::Surface_mesh<Point3>;

using CDT = hull_detail::NestingCdt<CK>;

// Closed frustum over the view's polygons between the near and far depths.
Mesh BuildCone(const ViewPolygons& view, double near_depth, double far_depth) {
  const CameraIntrinsics& k = view.camera.intrinsics;
  const Eigen::Matrix3d world_from_cam = view.camera.cam_from_world.RotationMatrix().transpose();
  const Eigen::Vector3d center = view.camera.Center();
  std::vector<Eigen::Vector3d> dirs;
  CDT cdt;
  std::vector<std::vector<CDT::Vertex_handle>> handles;
  for (const HullPolygon& poly : view.polygons) {
    std::vector<CDT::Vertex_handle> hs;
    for (const Eigen::Vector2d& px : poly.points) {
      const Eigen::Vector2d q((px.x() - k.cx) / k.fx, (px.y() - k.cy) / k.fy);
      CDT::Vertex_handle vh = cdt.insert(CK::Point_2(q.x(), q.y()));
      hs.push_back(vh);
    }
    handles.push_back(hs);
  }
  int next = 0;
  for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v) {
    v->info() = next++;
    dirs.push_back(world_from_cam * Eigen::Vector3d(v->point().x(), v->point().y(), 1.0));
  }
  for (const auto& hs : handles)
    for (std::size_t i = 0; i < hs.size(); ++i) cdt.insert_constraint(hs[i], hs[(i + 1) % hs.size()]);
  if (cdt.number_of_vertices() != dirs.size() || static_cast<int>(dirs.size()) != next)
    throw Error("exact hull (corefinement): polygon constraints intersect (self-intersecting silhouette polygon)");
  hull_detail::MarkDomains(cdt);
  std::vector<Point3> points;
  for (const auto& d : dirs) {
    const Eigen::Vector3d p = center + near_depth * d;
    points.emplace_back(p.x(), p.y(), p.z());
  }
  for (const auto& d : dirs) {
    const Eigen::Vector3d p = center + far_depth * d;
    points.emplace_back(p.x(), p.y(), p.z());
  }
  const std::size_t n = dirs.size();
  std::vector<std::vector<std::size_t>> polygons;
  for (auto fh = cdt.finite_faces_begin(); fh != cdt.finite_faces_end(); ++fh) {
    if (fh->info().nesting % 2 != 1) continue;
    const std::size_t a = fh->vertex(0)->info(), b = fh->vertex(1)->info(), c = fh->vertex(2)->info();
    polygons.push_back({a, c, b});
    polygons.push_back({a + n, b + n, c + n});
  }
  for (const auto& hs : handles)
    for (std::size_t i = 0; i < hs.size(); ++i) {
      const std::size_t a = hs[i]->info(), b = hs[(i + 1) % hs.size()]->info();
      polygons.push_back({a, b, b + n});
      polygons.push_back({a, b + n, a + n});
    }
  PMP::orient_polygon_soup(points, polygons);
  Mesh mesh;
  PMP::polygon_soup_to_polygon_mesh(points, polygons, mesh);
  if (!CGAL::is_closed(mesh)) throw Error("exact hull (corefinement): a cone polyhedron is not closed");
  PMP::orient_to_bound_a_volume(mesh);
  return mesh;
}

Mesh BoxMesh(const AxisBox& box) {
  Mesh m;
  std::vector<Mesh::Vertex_index> v;
  for (int c = 0; c < 8; ++c)
    v.push_back(m.add_vertex(Point3((c & 1) ? box.max.x() : box.min.x(), (c & 2) ? box.max.y() : box.min.y(),
                                    (c & 4) ? box.max.z() : box.min.z())));
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.add_face(v[q[0]], v[q[1]], v[q[2]]);
    m.add_face(v[q[0]], v[q[2]], v[q[3]]);
  }
  PMP::orient_to_bound_a_volume(m);
  return m;
}

double PolygonArea(const ViewPolygons& v) {
  double a = 0.0;
  for (const HullPolygon& p : v.polygons) a += SignedArea(p.points);
  return std::abs(a);
}

// A plane of plane_formulas.h (n.X + h = 0, solid side n.X + h <= 0) as the CGAL plane whose
// negative side clip() keeps.
K::Plane_3 ClipPlane(const hull_detail::PlaneCoefficients<double>& p) {
  return K::Plane_3(p.n[0], p.n[1], p.n[2], p.h);
}

}  // namespace

TriangleMesh ComputeExactVisualHullCorefinement(const std::vector<ViewPolygons>& views, const AxisBox& box,
                                                bool order_by_area, ExactHullSummary* summary, bool progress) {
  const Stopwatch watch;
  ExactHullSummary& s = *summary;
  Mesh result = BoxMesh(box);
  for (const ViewPolygons& v : views) {
    bool cuts = false;
    const double near_depth = hull_detail::NearDepth(v.camera, box, &cuts);
    if (!cuts) continue;
    const auto p = hull_detail::NearPlane<double>(v.camera.OpticalAxis(), v.camera.Center(), near_depth);
    PMP::clip(result, ClipPlane(p), CGAL::parameters::clip_volume(true));
  }
  for (const ViewPolygons& v : views) {
    if (!hull_detail::CutByFrustum(v, box)) continue;
    const auto d = hull_detail::FrustumCornerDirections(v.camera);
    const Eigen::Vector3d c = v.camera.Center();
    for (int k = 0; k < 4; ++k) {
      const auto p = hull_detail::FrustumPlane<double>(d[k], d[(k + 1) % 4], c);
      PMP::clip(result, ClipPlane(p), CGAL::parameters::clip_volume(true));
    }
  }
  std::vector<std::size_t> order(views.size());
  std::iota(order.begin(), order.end(), 0);
  if (order_by_area)
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t x, std::size_t y) { return PolygonArea(views[x]) < PolygonArea(views[y]); });
  Progress cone_progress("exact hull: corefinement", order.size(), progress, "cones");
  cone_progress.SetFirstLineAfter(1.0);
  for (std::size_t idx : order) {
    cone_progress.Add();
    const ViewPolygons& v = views[idx];
    if (v.polygons.empty()) continue;  // inverted with no background: nothing carved
    bool cuts = false;
    const double near_depth = hull_detail::NearDepth(v.camera, box, &cuts);
    Mesh cone = BuildCone(v, near_depth, hull_detail::FarDepth(v.camera, box));
    s.cone_faces += cone.number_of_faces();
    bool ok = v.inverted ? PMP::corefine_and_compute_difference(result, cone, result)
                         : PMP::corefine_and_compute_intersection(result, cone, result);
    if (!ok) {
      s.status = ExactHullStatus::kFailed;
      s.message = "CGAL corefinement failed at view " + std::to_string(idx);
      s.time_ms = watch.ElapsedMs();
      return {};
    }
    if (result.number_of_faces() == 0) break;
  }
  cone_progress.Done();
  TriangleMesh mesh;
  std::vector<int> index(result.number_of_vertices() + result.number_of_removed_vertices(), -1);
  for (auto vtx : result.vertices()) {
    const Point3& p = result.point(vtx);
    index[vtx.idx()] = static_cast<int>(mesh.vertices.size());
    mesh.vertices.emplace_back(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z()));
  }
  for (auto f : result.faces()) {
    std::vector<int> ids;
    for (auto vtx : CGAL::vertices_around_face(result.halfedge(f), result)) ids.push_back(index[vtx.idx()]);
    for (std::size_t t = 1; t + 1 < ids.size(); ++t) mesh.faces.push_back({ids[0], ids[t], ids[t + 1]});
  }
  s.time_ms = watch.ElapsedMs();
  hull_detail::FillSummaryFromMesh(mesh, &s);
  return mesh;
}

}  // namespace fvg
