// DTU scans as preprocessed by IDR / NeuS: cameras_sphere.npz with world_mat_i (rows 0-2:
// P = K [R | t], world to full-resolution pixels), scale_mat_i (maps the unit sphere that holds
// the object into world coordinates) and camera_mat_i (IDR's pixel normalisation, from which the
// calibration resolution follows: camera_mat(0,0) = 2 / W, camera_mat(1,1) = 2 / H).
//
// Resolution choice: the images are imported at the size found on disk (image_half_jpg is
// 800x600, half the 1600x1200 calibration), so K is scaled to the image (pixel-centre aware,
// CameraIntrinsics::Scaled) and the 1600x1200 masks are downscaled to the image size (area
// average, then >= 128 is object). The photos are never upsampled.
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <set>

#include "fvg/core/error.h"
#include "fvg/import/npy.h"
#include "plan.h"

namespace fvg::import_detail {

namespace fs = std::filesystem;

namespace {

Eigen::Matrix4d Matrix4FromNpy(const NpyArray& a, const std::string& where) {
  if (a.shape.size() != 2 || a.shape[1] != 4 || (a.shape[0] != 4 && a.shape[0] != 3))
    throw Error(where + ": expected a 4x4 (or 3x4) matrix");
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  for (std::size_t r = 0; r < a.shape[0]; ++r)
    for (std::size_t c = 0; c < 4; ++c) m(r, c) = a.at(r, c);
  if (!m.allFinite()) throw Error(where + ": matrix is not finite (NaN or Inf)");
  return m;
}

std::string Index(const char* pattern, int i) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, pattern, i);
  return buffer;
}

}  // namespace

ImportPlan PlanDtuNpz(const ImportOptions& options) {
  std::error_code ec;
  fs::path npz_path = options.input;
  if (fs::is_directory(options.input, ec)) npz_path = options.input / "cameras_sphere.npz";
  if (!fs::is_regular_file(npz_path, ec)) throw Error(PathString(npz_path) + ": no such file");
  const fs::path dir = npz_path.parent_path();
  const auto arrays = ReadNpz(npz_path);

  int count = 0;
  while (arrays.count("world_mat_" + std::to_string(count))) ++count;
  if (count == 0) throw Error(PathString(npz_path) + ": no world_mat_0 array");
  for (const auto& [key, array] : arrays) {
    if (key.rfind("world_mat_", 0) == 0 && key.rfind("world_mat_inv_", 0) != 0) {
      const std::string index = key.substr(10);
      const bool digits = !index.empty() && index.size() < 9 &&
                          index.find_first_not_of("0123456789") == std::string::npos;
      if (!digits || std::stoi(index) >= count || std::to_string(std::stoi(index)) != index)
        throw Error(PathString(npz_path) + ": " + key + ": world_mat indices must run 0.." +
                    std::to_string(count - 1) + " without gaps");
    }
  }

  const fs::path image_dir = dir / options.dtu_images;
  if (!fs::is_directory(image_dir, ec))
    throw Error(PathString(image_dir) + ": image folder not found (choose it with --images)");
  const fs::path mask_dir = options.mask_dir.empty() ? dir / "mask" : options.mask_dir;
  const bool have_masks = fs::is_directory(mask_dir, ec);

  ImportPlan plan;
  std::optional<Eigen::Matrix4d> common_scale_mat;
  bool scale_mats_differ = false;
  int calibration_width = 1600, calibration_height = 1200;  // DTU's camera, when camera_mat is absent
  const int n = options.max_views > 0 ? std::min(count, options.max_views) : count;
  for (int i = 0; i < n; ++i) {
    const std::string where = PathString(npz_path) + ": world_mat_" + std::to_string(i);
    const Eigen::Matrix4d world_mat = Matrix4FromNpy(arrays.at("world_mat_" + std::to_string(i)), where);
    CameraIntrinsics full;
    PlannedView view;
    CameraFromProjection(world_mat.topRows<3>(), where, &full, &view.cam_from_world, &view.extra);

    const std::string scale_key = "scale_mat_" + std::to_string(i);
    if (arrays.count(scale_key)) {
      const Eigen::Matrix4d scale_mat = Matrix4FromNpy(arrays.at(scale_key), PathString(npz_path) + ": " + scale_key);
      if (!common_scale_mat) common_scale_mat = scale_mat;
      // Kept per view (in source units) only when the views disagree; the first is in "source".
      else if (!scale_mat.isApprox(*common_scale_mat, 1e-12)) scale_mats_differ = true;
      if (scale_mats_differ) view.extra["scale_mat_source"] = MatrixToJson(scale_mat);
    }
    const std::string camera_key = "camera_mat_" + std::to_string(i);
    if (arrays.count(camera_key)) {
      const Eigen::Matrix4d camera_mat = Matrix4FromNpy(arrays.at(camera_key), PathString(npz_path) + ": " + camera_key);
      if (!(camera_mat(0, 0) > 0) || !(camera_mat(1, 1) > 0))
        throw Error(PathString(npz_path) + ": " + camera_key + ": diagonal must be positive");
      calibration_width = static_cast<int>(std::lround(2.0 / camera_mat(0, 0)));
      calibration_height = static_cast<int>(std::lround(2.0 / camera_mat(1, 1)));
    }
    full.width = calibration_width;
    full.height = calibration_height;

    view.name = Index("%03d", i);
    view.origin = where;
    view.image = FindImage(image_dir, Index("%03d", i));
    if (view.image.empty()) view.image = FindImage(image_dir, Index("%06d", i));
    if (view.image.empty())
      throw Error(where + ": image not found in " + PathString(image_dir) + " (tried " + Index("%03d", i) +
                  ".* and " + Index("%06d", i) + ".*)");
    if (have_masks) {
      view.mask = FindMask(mask_dir, Index("%03d", i));
      if (view.mask.empty()) view.mask = FindMask(mask_dir, Index("%06d", i));
      if (view.mask.empty())
        throw Error(where + ": mask not found in " + PathString(mask_dir) + " (tried " + Index("%03d", i) + ".png)");
      view.mask_source = MaskSource::kFile;
      view.mask_calibration_width = calibration_width;
      view.mask_calibration_height = calibration_height;
    }
    const std::string origin = view.origin;
    view.make_camera = [full, origin](int width, int height) {
      const double factor = static_cast<double>(width) / full.width;
      if (std::abs(factor * full.height - height) > 0.5)
        throw Error(origin + ": image is " + std::to_string(width) + "x" + std::to_string(height) +
                    ", not a scaled copy of the " + std::to_string(full.width) + "x" +
                    std::to_string(full.height) + " calibration");
      CameraIntrinsics c = full.Scaled(factor);
      c.width = width;
      c.height = height;
      return c;
    };
    view.extra["calibration_size"] = {full.width, full.height};
    plan.views.push_back(std::move(view));
  }

  plan.source["npz"] = PathString(npz_path);
  plan.source["images"] = PathString(image_dir);
  plan.source["masks"] = have_masks ? Json(PathString(mask_dir)) : Json(nullptr);
  plan.source["calibration_size"] = {calibration_width, calibration_height};
  plan.source["source_units"] = "mm";
  if (common_scale_mat) {
    // In the imported (metric) world: x_world = world_scale * (scale_mat * x_unit).
    const double world_scale = options.ResolvedWorldScale();
    const Eigen::Matrix4d metric = Eigen::Vector4d(world_scale, world_scale, world_scale, 1).asDiagonal() * *common_scale_mat;
    plan.source["scale_mat_source"] = MatrixToJson(*common_scale_mat);
    plan.source["scale_mat"] = MatrixToJson(metric);
    plan.source["scale_mats_differ"] = scale_mats_differ;
    // The unit sphere in world coordinates (isotropic scale_mat: centre + radius).
    const Eigen::Matrix3d linear = metric.topLeftCorner<3, 3>();
    const double radius = std::cbrt(std::abs(linear.determinant()));
    const bool isotropic = (linear - radius * Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= 1e-9 * radius;
    plan.source["unit_sphere_world"] = {{"center", ToJson(Eigen::Vector3d(metric.block<3, 1>(0, 3)))},
                                        {"radius", radius},
                                        {"isotropic", isotropic}};
  }
  plan.source["note"] =
      "The object leaves the frame in some views (mask_touches_border = true): pixels outside the "
      "image are unknown, not background.";
  return plan;
}

}  // namespace fvg::import_detail
