#pragma once
// From a dataset to a ready sphere compression (stages 2-3 for datasets with masks):
// masks and cameras, the hull test, the compression centre and the verified bounding sphere.
// Used by fvg-reconstruct, fvg-eval and the end-to-end pipeline, so that every app treats a
// dataset alike.
//
// Centre (docs/reconstruction.md, "Centre and sphere"): by default the deepest point of the
// visual hull (FindDeepestPoint: inside the hull by construction, and verified); the paper's
// least-squares centre of the centroid rays as an option. Sphere: from the silhouettes' extents
// around the centre, verified (EstimateBoundingSphere). When the silhouettes bound none (the
// object leaves the frame, so the views do not bound the hull there) and the dataset knows the
// object's sphere from its importer (DatasetSphere), that sphere is used; otherwise the error
// says what to give.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fvg/core/json.h"
#include "fvg/io/dataset.h"
#include "fvg/recon/center.h"
#include "fvg/recon/sphere_compression.h"
#include "fvg/recon/visual_hull_test.h"

namespace fvg {

enum class CenterChoice {
  kDeepest,       // deepest point of the visual hull (default)
  kCentroidRays,  // least-squares intersection of the rays through the silhouette centroids (the paper)
};
// "deepest" | "centroid-rays" (also "ls"); throws fvg::Error otherwise.
CenterChoice ParseCenterChoice(const std::string& text);
std::string ToString(CenterChoice choice);

// A sphere that holds the object, known from the dataset itself.
struct KnownSphere {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.0;
  std::string source;  // e.g. "source.unit_sphere_world"
};
// dataset.json's source.unit_sphere_world {center, radius} (fvg-import --format dtu-npz), else
// source.bounding_box {min, max} (Middlebury's published box: its circumscribed sphere); nullopt
// when it has neither. Throws fvg::Error naming the key when one is present but malformed.
std::optional<KnownSphere> DatasetSphere(const Dataset& dataset);

// The table the object rests on, when the dataset states it: fvg-render's scene.table.plane_z
// (the object rests on z = plane_z, whether or not the table is drawn), as a support plane
// (0, 0, 1, -plane_z) for VisualHullTestOptions. nullopt when the dataset states none (real
// photo sets: their world frame need not have a table at a known height). Throws fvg::Error
// naming the key when it is present but malformed.
std::optional<Eigen::Vector4d> DatasetSupportPlane(const Dataset& dataset);

// Whether a support plane bounds the visual hull (--table-plane): auto = the dataset's stated
// table (DatasetSupportPlane) when there is one; on = that, else the table z = 0; off = none.
// All cameras look from above, so without a plane the hull runs on below the object.
enum class TablePlaneChoice { kAuto, kOn, kOff };
// "auto" | "on" | "off"; throws fvg::Error otherwise.
TablePlaneChoice ParseTablePlaneChoice(const std::string& text);
std::string ToString(TablePlaneChoice choice);
std::optional<Eigen::Vector4d> ChooseSupportPlane(TablePlaneChoice choice, const Dataset& dataset);
// The lower corner of an axis-aligned box raised to a horizontal support plane (normal +z), so
// the exact hull's and voxel carving's cube stops at the table; other planes leave it.
Eigen::Vector3d RaiseToSupportPlane(Eigen::Vector3d box_min, const std::optional<Eigen::Vector4d>& plane);

struct SphereSetupOptions {
  VisualHullTestOptions hull;
  BoundingSphereOptions sphere;
  bool use_true_poses = false;  // cam_from_world_true where present (synthetic data)
  // Views with a silhouette covering >= this fraction of the image carve nothing; they are
  // kept (documented handling) and reported in `full_views`.
  double full_fraction = 0.99;
  CenterChoice center = CenterChoice::kDeepest;
  int center_resolution = 48;  // coarse carve of the deepest-point search (voxels along the box)
  // The sphere used when the silhouettes bound none (PrepareSphereSetup(Dataset) fills it from
  // DatasetSphere unless one is given).
  std::optional<KnownSphere> known_sphere;
  // PrepareSphereSetup(Dataset) sets hull.support_plane from it (ChooseSupportPlane) unless
  // hull.support_plane is given.
  TablePlaneChoice table_plane = TablePlaneChoice::kAuto;
  bool Check(std::string* why = nullptr) const;
};

struct SphereSetup {
  std::vector<Camera> cameras;
  std::vector<cv::Mat> masks;                        // CV_8UC1 0/255 (or coverage)
  std::vector<Eigen::Vector2d> centroids;            // per view, pixels
  std::vector<std::vector<Eigen::Vector2d>> contours;  // outer contour points per view
  std::vector<std::string> full_views;               // names of views with (nearly) full silhouettes
  std::vector<std::string> clipped_views;            // names of views whose silhouette touches the image border
  std::shared_ptr<VisualHullTest> hull;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // the compression centre (== sphere.center)
  std::string center_method;                         // "deepest point" | "centroid rays"
  std::string center_message;                        // how it was found
  double center_inside_distance = 0.0;               // HullInsideDistance(center), metres (< 0: outside)
  Eigen::Vector3d centroid_rays_center = Eigen::Vector3d::Zero();
  double center_rms_ray_distance = 0.0;
  bool centroid_rays_ok = false;                     // false: the rays gave no centre (parallel)
  // The compression's start sphere, centred on `center`.
  BoundingSphere sphere;
  std::string sphere_source;                         // "silhouettes" or the KnownSphere's source
  // A sphere known to hold the hull: `sphere` itself when that is verified around the centre;
  // else the verified (or the dataset's) sphere that `sphere` was enlarged from, which is then
  // also the hull test's bounding ball (VisualHullTestOptions::bounding_ball), so the parts of
  // the enlarged sphere outside it are outside the hull. The cube of the exact hull and of
  // voxel carving is drawn around it.
  BoundingSphere region;
  bool region_bounds_hull = false;                   // true: hull->options().bounding_ball is `region`
  double time_ms = 0.0;  // hull test + centre + sphere (no file reading)
  // Where the set-up's time goes (wall, ms): `time_ms` is hull_test + centroid_rays + first_sphere +
  // deepest_point + center_sphere; masks (per-view centroid and contours) and reading come before it.
  struct Times {
    double read_masks = 0.0;     // PrepareSphereSetup(Dataset): decoding the mask files
    double masks = 0.0;          // per-view centroid, contours, border and full checks
    double hull_test = 0.0;      // VisualHullTest: per-view fields, margins, outline sets
    double centroid_rays = 0.0;  // least-squares centre of the centroid rays
    double first_sphere = 0.0;   // verified sphere around it (EstimateBoundingSphere)
    double deepest_point = 0.0;  // coarse carve, pattern search, inside distance of the centre
    double center_sphere = 0.0;  // the sphere around the chosen centre
    Json ToJson() const;         // the fields by name (summary.json `setup_ms`)
  } times;
  // The set-up's part of the latency from masks in memory (what fvg-run and fvg-reconstruct
  // report as `latency.setup_ms`): the masks' centroids and contours, then `time_ms`.
  double LatencyMs() const { return times.masks + time_ms; }
};

// Reads every view's mask (fvg::Error naming the view when one has none: run fvg-silhouettes
// first, or when one is empty) and prepares the reconstruction.
SphereSetup PrepareSphereSetup(const Dataset& dataset, const SphereSetupOptions& options = {});
// Same from masks and cameras already in memory (masks: CV_8UC1, non-zero = object).
SphereSetup PrepareSphereSetup(std::vector<Camera> cameras, std::vector<cv::Mat> masks,
                               const std::vector<std::string>& view_names, const SphereSetupOptions& options = {});

}  // namespace fvg
