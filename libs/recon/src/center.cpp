#include "fvg/recon/center.h"

#include <Eigen/Dense>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <atomic>
#include <functional>
#include <cmath>
#include <sstream>

#include "fvg/core/error.h"
#include "coarse_carve.h"
#include "fvg/recon/sphere_grid.h"
#include "hull_internal.h"

namespace fvg {

Eigen::Vector3d TriangulateCentroidRays(const std::vector<Camera>& cameras,
                                        const std::vector<Eigen::Vector2d>& centroids, double* rms_ray_distance) {
  Require(cameras.size() == centroids.size(), "centre: " + std::to_string(cameras.size()) + " cameras but " +
                                                  std::to_string(centroids.size()) + " centroids");
  Require(cameras.size() >= 2, "centre: least-squares triangulation needs at least two views (got " +
                                   std::to_string(cameras.size()) + ")");
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  std::vector<Ray> rays;
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    Require(centroids[i].allFinite(), "centre: centroid of view " + std::to_string(i) + " is not finite");
    const Ray ray = cameras[i].ViewingRay(centroids[i]);
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - ray.direction * ray.direction.transpose();
    A += P;
    b += P * ray.origin;
    rays.push_back(ray);
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(A);
  Require(eig.eigenvalues()(0) > 1e-6 * static_cast<double>(cameras.size()),
          "centre: the centroid rays are (nearly) parallel; the centre is undetermined");
  const Eigen::Vector3d x = A.ldlt().solve(b);
  if (rms_ray_distance) {
    double sum = 0;
    for (const Ray& r : rays) sum += (x - r.origin).cross(r.direction).squaredNorm();
    *rms_ray_distance = std::sqrt(sum / rays.size());
  }
  return x;
}

double HullInsideDistance(const VisualHullTest& hull, const Eigen::Vector3d& point) {
  return recon_detail::InsideDepth(hull, point);
}

DeepestPoint FindDeepestPoint(const VisualHullTest& hull, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                              int resolution) {
  Require(resolution >= 4 && resolution <= 512, "deepest point: resolution must be in 4..512");
  Require(lo.allFinite() && hi.allFinite() && (hi - lo).minCoeff() > 0, "deepest point: empty or invalid box");
  const recon_detail::VoxelBox box = recon_detail::MakeVoxelBox(lo, hi, resolution);
  const recon_detail::CoarseCarve carve = recon_detail::CarveCoarse(hull, box, false, /*inside_only=*/true);
  DeepestPoint d;
  d.voxel_m = box.step;
  std::size_t best = 0;
  for (std::size_t i = 0; i < carve.depth_m.size(); ++i) {
    if (carve.depth_m[i] > 0) ++d.inside_voxels;
    if (carve.depth_m[i] > carve.depth_m[best]) best = i;
  }
  std::ostringstream os;
  if (!(carve.depth_m[best] > 0)) {
    os << "no voxel centre of a " << box.nx << "x" << box.ny << "x" << box.nz << " carve (" << box.step * 1000
       << " mm) is inside the visual hull";
    d.message = os.str();
    return d;
  }
  d.point = recon_detail::ClimbInsideDepth(hull, box.Center(best), 0.5 * box.step, box.step / 64, 2.0 * box.step,
                                           &d.depth_m);
  d.found = d.depth_m > 0 && hull.Contains(d.point);
  os << "deepest point of a " << box.nx << "x" << box.ny << "x" << box.nz << " carve (" << box.step * 1000
     << " mm voxels, " << d.inside_voxels << " inside), refined: " << d.depth_m * 1000 << " mm from the outline"
     << (d.found ? "" : " (rejected: not inside the hull)");
  d.message = os.str();
  return d;
}

bool BoundingSphereOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(margin >= 0.0)) return fail("margin must be >= 0");
  if (!(grow_factor > 1.0)) return fail("grow_factor must be > 1");
  if (max_grow_steps < 0) return fail("max_grow_steps must be >= 0");
  if (verify_resolution < 2) return fail("verify_resolution must be >= 2");
  return true;
}

namespace {

// The points in parallel (the hull test is thread-safe).
int CountInside(const VisualHullTest& hull, const Eigen::Vector3d& center, double radius,
                const std::vector<Eigen::Vector3d>& directions) {
  const HullAccess::Impl& impl = HullAccess::Get(hull);
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, directions.size(), 256), 0,
      [&](const tbb::blocked_range<std::size_t>& r, int inside) {
        std::size_t first = 0;
        for (std::size_t i = r.begin(); i < r.end(); ++i)
          if (impl.ContainsFrom(center + radius * directions[i], &first, nullptr)) ++inside;
        return inside;
      },
      std::plus<int>());
}

// Whether any of the points is inside: the first found ends the search (the verification only
// needs to know whether its sphere has a point inside; a sphere that grows after such a point
// has its next radius tested the same way). `hint`: a direction tested first, serially (set to
// the one found inside, if any), since a point inside one sphere often has its ray inside the
// next, larger one too.
bool AnyInside(const VisualHullTest& hull, const Eigen::Vector3d& center, double radius,
               const std::vector<Eigen::Vector3d>& directions, std::size_t* hint) {
  const HullAccess::Impl& impl = HullAccess::Get(hull);
  std::size_t first = 0;
  if (*hint < directions.size() && impl.ContainsFrom(center + radius * directions[*hint], &first, nullptr))
    return true;
  std::atomic<std::size_t> found{directions.size()};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, directions.size(), 256),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      std::size_t view = 0;
                      for (std::size_t i = r.begin(); i < r.end(); ++i) {
                        if ((i & 15) == 0 && found.load(std::memory_order_relaxed) != directions.size()) return;
                        if (impl.ContainsFrom(center + radius * directions[i], &view, nullptr)) {
                          found.store(i, std::memory_order_relaxed);
                          return;
                        }
                      }
                    });
  if (found.load() == directions.size()) return false;
  *hint = found.load();
  return true;
}

}  // namespace

int CountSpherePointsInsideHull(const VisualHullTest& hull, const Eigen::Vector3d& center, double radius,
                                int grid_resolution) {
  return CountInside(hull, center, radius, MakeSharedCubeSphereTopology(grid_resolution)->directions);
}

BoundingSphere EstimateBoundingSphere(const VisualHullTest& hull, const Eigen::Vector3d& center,
                                      const std::vector<std::vector<Eigen::Vector2d>>& silhouette_contours,
                                      const BoundingSphereOptions& options) {
  std::string why;
  Require(options.Check(&why), "bounding sphere options: ", why);
  Require(center.allFinite(), "bounding sphere: centre is not finite");
  Require(silhouette_contours.size() == hull.NumViews(),
          "bounding sphere: " + std::to_string(silhouette_contours.size()) + " contour sets for " +
              std::to_string(hull.NumViews()) + " views");
  BoundingSphere s;
  s.center = center;
  s.nearest_camera_distance = std::numeric_limits<double>::infinity();
  std::size_t nearest_view = 0;
  for (std::size_t i = 0; i < hull.NumViews(); ++i) {
    const Camera& cam = hull.camera(i);
    const Eigen::Vector3d C = cam.Center();
    const double D = (C - center).norm();
    if (D < s.nearest_camera_distance) {
      s.nearest_camera_distance = D;
      nearest_view = i;
    }
    Require(cam.Depth(center) > 0.0, "bounding sphere: the centre is behind camera " + std::to_string(i));
  }
  // Distance from the centre to the viewing rays through the silhouettes' boundary pixels: the
  // silhouette cones' cross-section at the centre (views in parallel; the largest of all).
  s.extent_radius = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, hull.NumViews(), 1), 0.0,
      [&](const tbb::blocked_range<std::size_t>& r, double extent) {
        for (std::size_t i = r.begin(); i < r.end(); ++i)
          for (const Eigen::Vector2d& p : silhouette_contours[i]) {
            const Ray ray = hull.camera(i).ViewingRay(p);
            extent = std::max(extent, (center - ray.origin).cross(ray.direction).norm());
          }
        return extent;
      },
      [](double a, double b) { return std::max(a, b); });
  Require(s.extent_radius > 0.0, "bounding sphere: no silhouette extent (every silhouette is empty)");
  double radius = (1.0 + options.margin) * s.extent_radius;
  // Silhouettes cut by the image border: the object is not fully in view there, so (with the
  // default outside-image policy "ignore") the visual hull is not bounded on that side and the
  // verified sphere has to grow; say so in the error.
  int clipped_views = 0;
  for (std::size_t i = 0; i < hull.NumViews(); ++i) {
    const CameraIntrinsics& k = hull.camera(i).intrinsics;
    for (const Eigen::Vector2d& p : silhouette_contours[i]) {
      if (p.x() < 1.0 || p.y() < 1.0 || p.x() > k.width - 2.0 || p.y() > k.height - 2.0) {
        ++clipped_views;
        break;
      }
    }
  }
  auto check_cameras = [&](double r) {
    if (r >= s.nearest_camera_distance) {
      std::ostringstream os;
      os << "bounding sphere: camera of view " << nearest_view << " is inside the sphere (distance "
         << s.nearest_camera_distance << " m from the centre, radius " << r << " m, grown " << s.grow_steps
         << " times); ";
      if (clipped_views > 0)
        os << clipped_views << " of " << hull.NumViews()
           << " silhouettes touch the image border: the object leaves the frame, so those views do not bound "
              "the visual hull there. Give the object's bounding sphere in dataset.json (source.unit_sphere_world "
              "{\"center\": [x, y, z], \"radius\": r}, as fvg-import writes for DTU, or source.bounding_box "
              "{\"min\", \"max\"}), or --outside-image outside when nothing of the object lies outside the "
              "frames, or use views that see the whole object (renders: fvg-render --distance)";
      else
        os << "the camera is too close to the object, or its silhouettes are wrong (check the masks)";
      throw Error(os.str());
    }
  };
  check_cameras(radius);
  // Built once per resolution and shared (every set-up verifies two spheres on the same grid).
  const std::shared_ptr<const SurfaceTopology> verify_grid = MakeSharedCubeSphereTopology(options.verify_resolution);
  const std::vector<Eigen::Vector3d>& verify_directions = verify_grid->directions;
  std::size_t inside_hint = verify_directions.size();
  for (;;) {
    if (!AnyInside(hull, center, radius, verify_directions, &inside_hint)) break;
    if (s.grow_steps >= options.max_grow_steps) {
      const int inside = CountInside(hull, center, radius, verify_directions);  // for the message
      throw Error("bounding sphere: " + std::to_string(inside) + " points of the sphere (radius " +
                  std::to_string(radius) + " m) are still inside the visual hull after " +
                  std::to_string(s.grow_steps) + " enlargements (silhouettes covering whole images?)");
    }
    radius *= options.grow_factor;
    ++s.grow_steps;
    check_cameras(radius);
  }
  s.radius = radius;
  std::ostringstream os;
  os << "extent radius " << s.extent_radius << " m, margin " << options.margin << ", grown " << s.grow_steps
     << " times, verified on " << 6 * options.verify_resolution * options.verify_resolution << " points";
  s.message = os.str();
  return s;
}

}  // namespace fvg
