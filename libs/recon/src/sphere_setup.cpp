#include "fvg/recon/sphere_setup.h"

#include <tbb/parallel_for.h>

#include <cmath>
#include <limits>
#include <sstream>

#include "fvg/core/error.h"
#include "fvg/core/parallel.h"
#include "fvg/core/progress.h"
#include "fvg/io/image_io.h"
#include "fvg/silhouette/silhouette.h"

namespace fvg {

CenterChoice ParseCenterChoice(const std::string& text) {
  if (text == "deepest") return CenterChoice::kDeepest;
  if (text == "centroid-rays" || text == "ls") return CenterChoice::kCentroidRays;
  throw Error("unknown centre '" + text + "' (expected deepest or centroid-rays)");
}

std::string ToString(CenterChoice choice) {
  return choice == CenterChoice::kDeepest ? "deepest" : "centroid-rays";
}

bool SphereSetupOptions::Check(std::string* why) const {
  if (!hull.Check(why) || !sphere.Check(why)) return false;
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(full_fraction > 0 && full_fraction <= 1)) return fail("full_fraction must be in (0, 1]");
  if (center_resolution < 8 || center_resolution > 256) return fail("center_resolution must be in 8..256");
  if (known_sphere && !(known_sphere->radius > 0 && known_sphere->center.allFinite()))
    return fail("the known sphere must have a finite centre and a positive radius");
  return true;
}

std::optional<KnownSphere> DatasetSphere(const Dataset& dataset) {
  if (!dataset.extra.contains("source") || !dataset.extra["source"].is_object()) return std::nullopt;
  const Json& source = dataset.extra["source"];
  const std::string file = (dataset.root / "dataset.json").string();
  auto vector3 = [&](const Json& j, const std::string& key) {
    Require(j.is_array() && j.size() == 3 && j[0].is_number() && j[1].is_number() && j[2].is_number(),
            file + ": " + key + " must be an array of 3 numbers");
    const Eigen::Vector3d v(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
    Require(v.allFinite(), file + ": " + key + " is not finite");
    return v;
  };
  if (source.contains("unit_sphere_world")) {
    const Json& s = source["unit_sphere_world"];
    Require(s.is_object() && s.contains("center") && s.contains("radius") && s["radius"].is_number(),
            file + ": source.unit_sphere_world needs 'center' [x, y, z] and 'radius'");
    KnownSphere k;
    k.center = vector3(s["center"], "source.unit_sphere_world.center");
    k.radius = s["radius"].get<double>();
    Require(k.radius > 0 && std::isfinite(k.radius), file + ": source.unit_sphere_world.radius must be positive");
    k.source = "source.unit_sphere_world";
    return k;
  }
  if (source.contains("bounding_box")) {
    const Json& b = source["bounding_box"];
    Require(b.is_object() && b.contains("min") && b.contains("max"),
            file + ": source.bounding_box needs 'min' and 'max' [x, y, z]");
    const Eigen::Vector3d lo = vector3(b["min"], "source.bounding_box.min");
    const Eigen::Vector3d hi = vector3(b["max"], "source.bounding_box.max");
    Require((hi - lo).minCoeff() > 0, file + ": source.bounding_box is empty (min >= max)");
    KnownSphere k;
    k.center = 0.5 * (lo + hi);
    k.radius = 0.5 * (hi - lo).norm();
    k.source = "source.bounding_box";
    return k;
  }
  return std::nullopt;
}

std::optional<Eigen::Vector4d> DatasetSupportPlane(const Dataset& dataset) {
  if (!dataset.extra.contains("scene") || !dataset.extra["scene"].is_object()) return std::nullopt;
  const Json& scene = dataset.extra["scene"];
  if (!scene.contains("table")) return std::nullopt;
  const std::string file = (dataset.root / "dataset.json").string();
  const Json& table = scene["table"];
  Require(table.is_object() && table.contains("plane_z") && table["plane_z"].is_number(),
          file + ": scene.table needs a number 'plane_z' (the height of the table the object rests on)");
  const double z = table["plane_z"].get<double>();
  Require(std::isfinite(z), file + ": scene.table.plane_z is not finite");
  return Eigen::Vector4d(0.0, 0.0, 1.0, -z);
}

TablePlaneChoice ParseTablePlaneChoice(const std::string& text) {
  if (text == "auto") return TablePlaneChoice::kAuto;
  if (text == "on") return TablePlaneChoice::kOn;
  if (text == "off") return TablePlaneChoice::kOff;
  throw Error("unknown table plane choice '" + text + "' (expected auto, on or off)");
}

std::string ToString(TablePlaneChoice choice) {
  switch (choice) {
    case TablePlaneChoice::kAuto: return "auto";
    case TablePlaneChoice::kOn: return "on";
    case TablePlaneChoice::kOff: return "off";
  }
  return "?";
}

std::optional<Eigen::Vector4d> ChooseSupportPlane(TablePlaneChoice choice, const Dataset& dataset) {
  if (choice == TablePlaneChoice::kOff) return std::nullopt;
  const auto stated = DatasetSupportPlane(dataset);
  if (stated || choice == TablePlaneChoice::kAuto) return stated;
  return Eigen::Vector4d(0.0, 0.0, 1.0, 0.0);
}

Eigen::Vector3d RaiseToSupportPlane(Eigen::Vector3d box_min, const std::optional<Eigen::Vector4d>& plane) {
  if (plane && plane->head<3>() == Eigen::Vector3d::UnitZ()) box_min.z() = std::max(box_min.z(), -(*plane)[3]);
  return box_min;
}

SphereSetup PrepareSphereSetup(std::vector<Camera> cameras, std::vector<cv::Mat> masks,
                               const std::vector<std::string>& names, const SphereSetupOptions& options) {
  std::string why;
  Require(options.Check(&why), "sphere setup options: ", why);
  Require(cameras.size() == masks.size() && names.size() == masks.size(), "sphere setup: inconsistent view counts");
  Require(cameras.size() >= 2, "sphere setup: at least two views are needed (got " + std::to_string(cameras.size()) + ")");
  SphereSetup s;
  Stopwatch part;
  auto lap = [&part](double* into) {
    *into = part.ElapsedMs();
    part.Restart();
  };
  // Per view (in parallel): centroid and outer contour points.
  std::vector<Silhouette> silhouettes(masks.size());
  tbb::parallel_for(std::size_t{0}, masks.size(), [&](std::size_t i) {
    // AnalyzeMask takes every non-zero pixel as object.
    const cv::Mat object = options.hull.mask_is_coverage ? cv::Mat(masks[i] >= 128) : masks[i];
    silhouettes[i] = AnalyzeMask(object, SilhouetteOptions::NoCleaning());
  });
  for (std::size_t i = 0; i < masks.size(); ++i) {
    const Silhouette& sil = silhouettes[i];
    Require(!sil.empty(), "view '" + names[i] + "': empty silhouette (no object pixel in its mask)");
    if (sil.area_px >= options.full_fraction * masks[i].total()) s.full_views.push_back(names[i]);
    if (sil.touches_border) s.clipped_views.push_back(names[i]);
    s.centroids.push_back(sil.centroid);
    std::vector<Eigen::Vector2d> outer;
    for (const Contour& c : sil.contours)
      if (!c.is_hole) outer.insert(outer.end(), c.points.begin(), c.points.end());
    s.contours.push_back(std::move(outer));
  }
  lap(&s.times.masks);
  Stopwatch watch;
  s.cameras = std::move(cameras);
  s.masks = std::move(masks);
  s.hull = std::make_shared<VisualHullTest>(s.cameras, s.masks, options.hull);
  lap(&s.times.hull_test);

  // The paper's centre: the centroid rays' least-squares point (also the first guess of the
  // sphere, whose box the deepest point is searched in).
  std::string rays_error;
  try {
    s.centroid_rays_center = TriangulateCentroidRays(s.cameras, s.centroids, &s.center_rms_ray_distance);
    s.centroid_rays_ok = true;
  } catch (const Error& e) {
    rays_error = e.what();
  }
  lap(&s.times.centroid_rays);
  // A first verified sphere: from the silhouettes around the centroid-ray centre, else the
  // dataset's own sphere.
  auto from_known = [&](const std::string& reason) {
    if (!options.known_sphere) throw Error(reason);
    s.sphere = BoundingSphere{};
    s.sphere.center = options.known_sphere->center;
    s.sphere.radius = options.known_sphere->radius;
    s.sphere.message = "the dataset's sphere (" + options.known_sphere->source + "), since the silhouettes bound none: " + reason;
    s.sphere_source = options.known_sphere->source;
  };
  if (s.centroid_rays_ok) {
    try {
      s.sphere = EstimateBoundingSphere(*s.hull, s.centroid_rays_center, s.contours, options.sphere);
      s.sphere_source = "silhouettes";
    } catch (const Error& e) {
      from_known(e.what());
    }
  } else {
    from_known(rays_error);
  }
  lap(&s.times.first_sphere);

  // The first sphere holds the hull: outside it is outside (the bounding ball), so the deepest
  // point is searched inside it and not in its cube's corners, where views that do not see a
  // point carve nothing. Cleared again below if a sphere is verified around the centre.
  s.region = s.sphere;
  s.hull->SetBoundingBall(VisualHullTestOptions::Ball{s.region.center, s.region.radius});
  if (options.center == CenterChoice::kDeepest) {
    const Eigen::Vector3d r = Eigen::Vector3d::Constant(s.sphere.radius);
    const DeepestPoint deepest =
        FindDeepestPoint(*s.hull, s.sphere.center - r, s.sphere.center + r, options.center_resolution);
    if (deepest.found) {
      s.center = deepest.point;
      s.center_method = "deepest point";
      s.center_message = deepest.message;
    } else {
      Require(s.centroid_rays_ok, "centre: " + deepest.message + ", and the centroid rays give none: " + rays_error);
      s.center = s.centroid_rays_center;
      s.center_method = "centroid rays";
      s.center_message = "centroid-ray centre, since the deepest-point search failed: " + deepest.message;
    }
  } else {
    Require(s.centroid_rays_ok, rays_error);
    s.center = s.centroid_rays_center;
    s.center_method = "centroid rays";
    std::ostringstream os;
    os << "least-squares point of the " << s.cameras.size() << " centroid rays (rms distance "
       << s.center_rms_ray_distance * 1000 << " mm)";
    s.center_message = os.str();
  }
  s.center_inside_distance = HullInsideDistance(*s.hull, s.center);
  lap(&s.times.deepest_point);

  // The sphere around the chosen centre: from the silhouettes, a verified sphere of its own around
  // the centre (every point of it carved by some view, so the compression starts outside the hull
  // everywhere and the cube of the exact hull and voxel carving stays tight); else the verified
  // one enlarged to be centred there (it holds the verified sphere, hence the hull, but reaches
  // past the verified region, where under `ignore` a view that does not see a point leaves it
  // uncarved: the message says so).
  const double shift = (s.center - s.sphere.center).norm();
  bool reestimated = false;
  std::string own_sphere_error;
  s.hull->SetBoundingBall(std::nullopt);  // the views alone verify a new sphere
  if (shift > 0 && s.sphere_source == "silhouettes") {
    try {
      s.sphere = EstimateBoundingSphere(*s.hull, s.center, s.contours, options.sphere);
      reestimated = true;
    } catch (const Error& e) {
      own_sphere_error = e.what();
    }
  }
  if (reestimated) s.region = s.sphere;
  if (shift > 0 && !reestimated) {
    std::ostringstream os;
    os << s.sphere.message << "; enlarged by " << shift << " m to be centred on the " << s.center_method;
    if (!own_sphere_error.empty()) os << " (no verified sphere of its own: " << own_sphere_error << ")";
    // The sphere it was enlarged from holds the hull: outside it is outside, so the enlarged
    // sphere's surplus (where views that all look from one side, or do not see a point under
    // `ignore`, carve nothing) starts as carved. Only when the centre is clearly inside it.
    const double centre_depth = s.region.radius - (s.center - s.region.center).norm();
    if (centre_depth > 0.05 * s.region.radius) {
      s.hull->SetBoundingBall(VisualHullTestOptions::Ball{s.region.center, s.region.radius});
      s.region_bounds_hull = true;
      os << "; outside the " << (s.sphere_source == "silhouettes" ? "verified sphere" : "dataset's sphere")
         << " (radius " << s.region.radius << " m) is outside the hull";
    } else {
      s.region.center = s.center;
      s.region.radius += shift;
    }
    s.sphere.center = s.center;
    s.sphere.radius += shift;
    s.sphere.message = os.str();
  }
  lap(&s.times.center_sphere);
  s.time_ms = watch.ElapsedMs();
  return s;
}

SphereSetup PrepareSphereSetup(const Dataset& dataset, const SphereSetupOptions& options) {
  Stopwatch reading;
  std::vector<std::string> names;
  for (std::size_t i = 0; i < dataset.views.size(); ++i) {
    const DatasetView& v = dataset.views[i];
    Require(dataset.HasMask(i), (dataset.root / "dataset.json").string() + ": view '" + v.name +
                                    "' has no mask (run fvg-silhouettes on the dataset first)");
    names.push_back(v.name);
  }
  Progress progress("reading masks", dataset.views.size(), true, "views");
  progress.SetFirstLineAfter(1.0);
  std::vector<cv::Mat> masks(dataset.views.size());
  // Decoding the files is independent per view; the error of the first failing view is rethrown.
  ForEachInParallel(masks.size(), [&](std::size_t i) { masks[i] = ReadViewMask(dataset, i); });
  progress.Done();
  SphereSetupOptions o = options;
  if (!o.known_sphere) o.known_sphere = DatasetSphere(dataset);
  if (!o.hull.support_plane) o.hull.support_plane = ChooseSupportPlane(o.table_plane, dataset);
  const double read_ms = reading.ElapsedMs();
  SphereSetup s = PrepareSphereSetup(o.use_true_poses ? dataset.TrueCameras() : dataset.GivenCameras(),
                                     std::move(masks), names, o);
  s.times.read_masks = read_ms;
  return s;
}

}  // namespace fvg
