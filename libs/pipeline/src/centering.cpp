#include "fvg/pipeline/centering.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "fvg/core/error.h"
#include "fvg/core/progress.h"
#include "fvg/recon/center.h"

namespace fvg {

bool CenteringOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(gain > 0 && gain <= 1.5)) return fail("centring gain must be in (0, 1.5]");
  if (!(tolerance_px > 0)) return fail("centring tolerance must be positive");
  if (max_iterations < 1) return fail("centring max_iterations must be at least 1");
  if (!(min_blob_area_px >= 0)) return fail("centring min_blob_area_px must be >= 0");
  if (probe_views < 0) return fail("centring probe_views must be >= 0");
  if (!(probe_baseline_fraction >= 0 && probe_baseline_fraction < 1))
    return fail("centring probe_baseline_fraction must be in [0, 1)");
  std::string s;
  if (!silhouette.Check(&s)) return fail("centring silhouette options: " + s);
  return true;
}

std::string ToString(CenteringStatus status) {
  switch (status) {
    case CenteringStatus::kConverged: return "converged";
    case CenteringStatus::kNotInView: return "not_in_view";
    case CenteringStatus::kLostObject: return "lost_object";
    case CenteringStatus::kNotConverged: return "not_converged";
  }
  return "unknown";
}

Camera DownLookingCamera(const CameraIntrinsics& intrinsics, const Eigen::Vector3d& camera_center) {
  // x_cam = +x_world, y_cam = -y_world, z_cam = -z_world (looking down, image up = +y).
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  Camera camera;
  camera.intrinsics = intrinsics;
  camera.cam_from_world = Rigid3d(r, -(r * camera_center));
  return camera;
}

namespace {

Camera MovedCamera(const Camera& camera, const Eigen::Vector3d& new_center) {
  Camera moved = camera;
  moved.cam_from_world.translation = -(camera.cam_from_world.rotation * new_center);
  return moved;
}

struct Blob {
  bool found = false;
  Silhouette silhouette;
};

Blob FindBlob(const ImageSource& source, const Camera& camera, const CenteringOptions& options) {
  const cv::Mat image = source(camera);
  Require(!image.empty(), "centring: the image source returned an empty image");
  Require(image.cols == camera.intrinsics.width && image.rows == camera.intrinsics.height,
          "centring: the image source returned an image of another size than the camera's");
  Blob blob;
  blob.silhouette = ExtractSilhouette(image, options.silhouette);
  blob.found = !blob.silhouette.empty() && blob.silhouette.area_px >= options.min_blob_area_px;
  return blob;
}

std::string Fmt(double v, int precision = 2) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(precision);
  s << v;
  return s.str();
}

}  // namespace

CenteringResult CenterOnObject(const ImageSource& source, const Camera& initial,
                               const CenteringOptions& options) {
  std::string why;
  Require(options.Check(&why), "centring: ", why);
  Require(static_cast<bool>(source), "centring: no image source");
  Require(initial.IsValid(&why), "centring: initial camera: ", why);
  Require(initial.OpticalAxis().dot(-Eigen::Vector3d::UnitZ()) > std::cos(1e-3),
          "centring: the initial camera must look straight down (optical axis -z)");
  const double height = initial.Center().z();
  Require(height > 0, "centring: the initial camera must be above the table (z > 0)");

  Stopwatch watch;
  CenteringResult result;
  const CameraIntrinsics& k = initial.intrinsics;
  const Eigen::Vector2d principal(k.cx, k.cy);
  Camera camera = initial;
  double depth = height;  // nothing seen yet: the table's depth is the only one known
  bool have_previous = false;
  Eigen::Vector2d previous_centroid = Eigen::Vector2d::Zero();
  Eigen::Vector3d previous_move = Eigen::Vector3d::Zero();
  result.status = CenteringStatus::kNotConverged;

  for (int it = 0; it < options.max_iterations; ++it) {
    const Blob blob = FindBlob(source, camera, options);
    if (!blob.found) {
      result.final_camera = camera;
      result.status = it == 0 ? CenteringStatus::kNotInView : CenteringStatus::kLostObject;
      result.message =
          it == 0 ? "object not in view: blob analysis found no blob of at least " +
                        Fmt(options.min_blob_area_px, 0) + " px in the initial image (camera at (" +
                        Fmt(camera.Center().x(), 3) + ", " + Fmt(camera.Center().y(), 3) + ", " +
                        Fmt(camera.Center().z(), 3) + ") m)"
                  : "object lost during centring at iteration " + std::to_string(it) +
                        ": no blob in the image";
      result.time_ms = watch.ElapsedMs();
      return result;
    }
    CenteringIteration record;
    record.iteration = it;
    record.cam_from_world = camera.cam_from_world;
    record.camera_center = camera.Center();
    record.centroid = blob.silhouette.centroid;
    record.error_px = blob.silhouette.centroid - principal;
    record.error_norm_px = record.error_px.norm();
    record.blob_area_px = blob.silhouette.area_px;
    record.touches_border = blob.silhouette.touches_border;

    // Depth from the image motion caused by the last move: Δp = -(fx tx, fy ty) / Z.
    if (have_previous) {
      const Eigen::Vector3d move_cam = camera.cam_from_world.rotation * previous_move;
      const Eigen::Vector2d a(k.fx * move_cam.x(), k.fy * move_cam.y());
      const Eigen::Vector2d dp = record.centroid - previous_centroid;
      const double along = a.dot(dp);
      if (along < 0 && dp.norm() > 0.5 && a.norm() > 0) {
        depth = std::clamp(-a.squaredNorm() / along, 0.02 * height, height);
      }
    }
    record.depth_estimate = depth;

    if (record.error_norm_px <= options.tolerance_px) {
      result.iterations.push_back(record);
      result.status = CenteringStatus::kConverged;
      break;
    }
    // Move parallel to the table so that the blob's centroid goes toward the principal point.
    const Eigen::Vector3d move_cam(options.gain * depth * record.error_px.x() / k.fx,
                                   options.gain * depth * record.error_px.y() / k.fy, 0.0);
    Eigen::Vector3d move_world = camera.cam_from_world.rotation.conjugate() * move_cam;
    move_world.z() = 0.0;  // the axis is vertical; keep the height exactly
    record.move_world = move_world;
    result.iterations.push_back(record);
    previous_centroid = record.centroid;
    previous_move = move_world;
    have_previous = true;
    camera = MovedCamera(camera, camera.Center() + move_world);
  }
  result.final_camera = camera;
  const CenteringIteration& last = result.iterations.back();
  if (result.status != CenteringStatus::kConverged) {
    result.message = "centring did not converge in " + std::to_string(options.max_iterations) +
                     " iterations: the centroid is still " + Fmt(last.error_norm_px) +
                     " px from the principal point (tolerance " + Fmt(options.tolerance_px) + " px)";
    result.time_ms = watch.ElapsedMs();
    return result;
  }

  // Rough centre: rays through the blob centroids of the centring images and of probe views.
  std::vector<Camera> cameras;
  std::vector<Eigen::Vector2d> centroids;
  for (const auto& r : result.iterations) {
    if (r.touches_border) continue;  // a cut blob's centroid is biased
    cameras.push_back({k, r.cam_from_world});
    centroids.push_back(r.centroid);
  }
  const double baseline = options.probe_baseline_fraction * height;
  for (int p = 0; p < options.probe_views && baseline > 0; ++p) {
    const double angle = 2.0 * M_PI * p / options.probe_views;
    const Camera probe = MovedCamera(
        camera, camera.Center() + baseline * Eigen::Vector3d(std::cos(angle), std::sin(angle), 0.0));
    const Blob blob = FindBlob(source, probe, options);
    if (!blob.found || blob.silhouette.touches_border) continue;
    result.probe_cameras.push_back(probe);
    cameras.push_back(probe);
    centroids.push_back(blob.silhouette.centroid);
  }
  result.views_for_center = static_cast<int>(cameras.size());
  bool triangulated = false;
  if (cameras.size() >= 2) {
    try {
      result.rough_center = TriangulateCentroidRays(cameras, centroids, &result.triangulation_rms_m);
      // A point above the camera or below the table is not a centre.
      triangulated = result.rough_center.allFinite() && result.rough_center.z() > -0.01 &&
                     result.rough_center.z() < height;
    } catch (const Error&) {
      triangulated = false;
    }
  }
  if (!triangulated) {
    result.rough_center = camera.Center() + depth * camera.OpticalAxis();
    result.triangulation_rms_m = 0.0;
  }
  // Rough radius: half the blob's bounding-box diagonal at the centre's depth.
  const Blob final_blob = FindBlob(source, camera, options);
  if (final_blob.found) {
    const cv::Rect& box = final_blob.silhouette.bbox;
    const double half_diag_px = 0.5 * std::hypot(box.width, box.height);
    result.rough_radius = half_diag_px * camera.Depth(result.rough_center) / std::min(k.fx, k.fy);
  }
  std::ostringstream msg;
  msg << "centred in " << result.iterations.size() << " images (last error "
      << Fmt(last.error_norm_px) << " px); rough centre (" << Fmt(result.rough_center.x(), 4) << ", "
      << Fmt(result.rough_center.y(), 4) << ", " << Fmt(result.rough_center.z(), 4) << ") m from "
      << result.views_for_center << (triangulated ? " views" : " views (depth fallback)")
      << ", rough radius " << Fmt(result.rough_radius, 4) << " m";
  result.message = msg.str();
  result.time_ms = watch.ElapsedMs();
  return result;
}

void ThrowIfFailed(const CenteringResult& result) {
  if (!result.Converged()) throw Error("detection and centring: " + result.message);
}

Json CenteringResult::ToJson() const {
  Json j;
  j["status"] = ToString(status);
  j["message"] = message;
  j["rough_center"] = fvg::ToJson(rough_center);
  j["rough_radius"] = rough_radius;
  j["triangulation_rms_m"] = triangulation_rms_m;
  j["views_for_center"] = views_for_center;
  j["time_ms"] = time_ms;
  j["final_cam_from_world"] = fvg::ToJson(final_camera.cam_from_world);
  Json its = Json::array();
  for (const auto& r : iterations) {
    its.push_back({{"iteration", r.iteration},
                   {"cam_from_world", fvg::ToJson(r.cam_from_world)},
                   {"camera_center", fvg::ToJson(r.camera_center)},
                   {"centroid", fvg::ToJson(r.centroid)},
                   {"error_px", fvg::ToJson(r.error_px)},
                   {"error_norm_px", r.error_norm_px},
                   {"blob_area_px", r.blob_area_px},
                   {"touches_border", r.touches_border},
                   {"depth_estimate", r.depth_estimate},
                   {"move_world", fvg::ToJson(r.move_world)}});
  }
  j["iterations"] = its;
  Json probes = Json::array();
  for (const auto& c : probe_cameras) probes.push_back(fvg::ToJson(c.cam_from_world));
  j["probe_cam_from_world"] = probes;
  return j;
}

}  // namespace fvg
