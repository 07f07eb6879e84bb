#pragma once
// Centre of mass and bounding sphere (stage 3).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "fvg/core/camera.h"
#include "fvg/recon/visual_hull_test.h"

namespace fvg {

// Least-squares triangulation of the rays through the silhouette centroids (pixels): the point
// minimising the sum of squared distances to the rays. Throws fvg::Error with fewer than two
// views or when the rays are (nearly) parallel. `rms_ray_distance` (metres) if given.
Eigen::Vector3d TriangulateCentroidRays(const std::vector<Camera>& cameras,
                                        const std::vector<Eigen::Vector2d>& centroids,
                                        double* rms_ray_distance = nullptr);

// The deepest point of the visual hull inside the box [lo, hi]: the maximum over the centres of
// a coarse carve (`resolution` voxels along the box's longest side) of the inside distance (the
// smallest over the views of the distance of the projection to the silhouette outline, in
// metres at the point's depth; also bounded by the support plane), refined by a pattern search
// within two voxels. Inside the hull by construction: `found` only when that distance is
// positive and VisualHullTest::Contains agrees.
struct DeepestPoint {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  double depth_m = 0.0;     // inside distance at `point` (radius of a ball inside every cone, to first order)
  double voxel_m = 0.0;     // voxel edge of the coarse carve
  int inside_voxels = 0;    // voxels of the coarse carve inside the hull
  bool found = false;
  std::string message;
};
DeepestPoint FindDeepestPoint(const VisualHullTest& hull, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                              int resolution = 48);

// Inside distance (see FindDeepestPoint) of one point; negative outside the hull.
double HullInsideDistance(const VisualHullTest& hull, const Eigen::Vector3d& point);

struct BoundingSphereOptions {
  double margin = 0.15;        // safety margin epsilon, relative: rs = (1 + margin) * extent radius
  double grow_factor = 1.15;   // each verification failure multiplies rs by this
  int max_grow_steps = 30;     // then fvg::Error
  int verify_resolution = 24;  // cube-sphere N of the verification grid (6 N^2 points)
  bool Check(std::string* why = nullptr) const;
};

struct BoundingSphere {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.0;          // verified radius
  double extent_radius = 0.0;   // from the silhouette extents, before the margin
  int grow_steps = 0;           // times the radius had to grow in verification
  double nearest_camera_distance = 0.0;  // from the centre
  std::string message;          // how it was obtained (human readable)
};

// Radius from the silhouette extents: per view the largest distance from the centre to the
// viewing rays through the silhouette's contour points (the cone's cross-section at the centre's
// depth), maxed over views, times (1 + margin). Then verified with `hull`: every point of a
// verification grid on the sphere must lie outside the visual hull; otherwise rs grows.
// `silhouette_contours[i]` are the pixel points of view i's outer contour(s) (bbox corners do).
// Throws fvg::Error when a camera lies inside the sphere (centre closer than rs to a camera),
// the sphere cannot be verified within max_grow_steps, or inputs are inconsistent.
BoundingSphere EstimateBoundingSphere(const VisualHullTest& hull, const Eigen::Vector3d& center,
                                      const std::vector<std::vector<Eigen::Vector2d>>& silhouette_contours,
                                      const BoundingSphereOptions& options = {});

// Verification alone: number of grid points of the sphere (c, r) inside the visual hull.
int CountSpherePointsInsideHull(const VisualHullTest& hull, const Eigen::Vector3d& center, double radius,
                                int grid_resolution);

}  // namespace fvg
