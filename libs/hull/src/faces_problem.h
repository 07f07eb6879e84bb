#pragma once
// Private header of libs/hull: the per-face algorithm's description of its input (shared
// read-only by all face tasks; exact numbers are created from these doubles inside each task,
// so tasks share no CGAL object): planes, views with culling grids and convex-hull planes,
// bounding planes, and every plane's exact coefficients, all from one template (PlaneOf).
#include <CGAL/Mpzf.h>

#include <Eigen/Core>
#include <array>
#include <climits>
#include <vector>

#include "fvg/hull/exact_hull.h"
#include "plane_formulas.h"

namespace fvg::hull_detail::faces {

using Zf = CGAL::Mpzf;  // exact ring arithmetic on doubles: no division, no gcd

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
  // Exact coefficients (n, h) of every plane id, then of the two wedge planes of every cone
  // plane id p (entries aux_base + 2p: alpha = 0, contains ray b; aux_base + 2p + 1: beta = 0,
  // contains ray a), computed once from the input doubles.
  using ZPlane = PlaneCoefficients<Zf>;
  std::vector<ZPlane> zplanes;
  // The same planes in double (n, h) for conservative skipping tests only.
  std::vector<std::array<double, 4>> dplanes;
  int aux_base = 0;
  // Exact points of the arrangements evaluated from the input doubles (ExactHullOptions::
  // direct_exact_points) instead of through CGAL's lazy construction DAGs.
  bool direct_points = true;
};


// Ray direction of vertex k (cyclic) of contour `contour`.
const Eigen::Vector3d& DirectionAt(const ViewData& v, int contour, int k);

// Plane `id` (n.X + h = 0, orientation as in plane_formulas.h) in the number type T, from the
// input doubles: the one construction of every plane for every number type.
template <class T>
PlaneCoefficients<T> PlaneOf(const Problem& pb, int id) {
  const PlaneDef& def = pb.planes[id];
  switch (def.kind) {
    case PlaneKind::kCone: {
      const ViewData& v = pb.views[def.view];
      return ConePlane<T>(DirectionAt(v, def.contour, def.edge), DirectionAt(v, def.contour, def.edge + 1), v.center);
    }
    case PlaneKind::kBox: return BoxPlane<T>(def.box_axis, def.box_upper, pb.box.min[def.box_axis], pb.box.max[def.box_axis]);
    case PlaneKind::kFrustum: {
      const ViewData& v = pb.views[def.view];
      return FrustumPlane<T>(v.frustum[def.box_axis], v.frustum[(def.box_axis + 1) % 4], v.center);
    }
    case PlaneKind::kNear: {
      const ViewData& v = pb.views[def.view];
      return NearPlane<T>(v.axis, v.center, v.near_depth);
    }
  }
  return {};
}

// The two wedge planes of cone plane `id` (plane_formulas.h WedgePlanes) in the number type T.
template <class T>
std::array<PlaneCoefficients<T>, 2> WedgePlanesOf(const Problem& pb, int id) {
  const PlaneDef& def = pb.planes[id];
  const ViewData& v = pb.views[def.view];
  return WedgePlanes<T>(DirectionAt(v, def.contour, def.edge), DirectionAt(v, def.contour, def.edge + 1), v.center);
}

Problem BuildProblem(const std::vector<ViewPolygons>& views, const AxisBox& box);

}  // namespace fvg::hull_detail::faces
