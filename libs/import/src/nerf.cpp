// NeRF-synthetic scenes (Mildenhall et al. 2020): transforms_<split>.json with camera_angle_x and,
// per frame, file_path (without extension) and a 4x4 camera-to-world transform_matrix in
// OpenGL/Blender camera axes (x right, y up, camera looks down -z). Our cameras are OpenCV
// (x right, y down, +z forward): world_from_cam_cv = world_from_cam_gl * diag(1, -1, -1).
// Focal length f = 0.5 * W / tan(0.5 * camera_angle_x) (square pixels; camera_angle_y or fl_y
// when given); principal point at the image centre ((W - 1) / 2 with pixel (0,0) at the centre of
// the top-left pixel, which is where Blender puts the optical axis). Alpha is the silhouette.
#include <Eigen/SVD>
#include <cmath>
#include <set>

#include "fvg/core/error.h"
#include "plan.h"

namespace fvg::import_detail {

namespace fs = std::filesystem;

namespace {

double OptionalNumber(const Json& j, const char* key, const std::string& where) {
  if (!j.contains(key)) return std::nan("");
  if (!j[key].is_number()) throw Error(where + ": '" + key + "' must be a number");
  const double v = j[key].get<double>();
  if (!std::isfinite(v)) throw Error(where + ": '" + key + "' is not finite");
  return v;
}

}  // namespace

ImportPlan PlanNerf(const ImportOptions& options) {
  std::error_code ec;
  fs::path json_path = options.input;
  if (fs::is_directory(options.input, ec)) json_path = options.input / ("transforms_" + options.nerf_split + ".json");
  if (!fs::is_regular_file(json_path, ec)) throw Error(PathString(json_path) + ": no such file");
  const fs::path dir = json_path.parent_path();
  const std::string file = PathString(json_path);
  const Json root = ReadJsonFile(json_path);
  if (!root.is_object()) throw Error(file + ": expected a JSON object");

  // Intrinsics: camera_angle_x (original NeRF) or fl_x/fl_y/cx/cy (instant-ngp style files).
  const double angle_x = OptionalNumber(root, "camera_angle_x", file);
  const double angle_y = OptionalNumber(root, "camera_angle_y", file);
  const double fl_x = OptionalNumber(root, "fl_x", file), fl_y = OptionalNumber(root, "fl_y", file);
  const double cx_given = OptionalNumber(root, "cx", file), cy_given = OptionalNumber(root, "cy", file);
  if (std::isnan(angle_x) && std::isnan(fl_x)) throw Error(file + ": needs 'camera_angle_x' (or 'fl_x')");
  if (!std::isnan(angle_x) && !(angle_x > 0 && angle_x < M_PI)) throw Error(file + ": camera_angle_x must be in (0, pi)");
  const auto make_camera = [=](int width, int height) {
    CameraIntrinsics c;
    c.width = width;
    c.height = height;
    c.fx = !std::isnan(fl_x) ? fl_x : 0.5 * width / std::tan(0.5 * angle_x);
    c.fy = !std::isnan(fl_y) ? fl_y : (!std::isnan(angle_y) ? 0.5 * height / std::tan(0.5 * angle_y) : c.fx);
    // instant-ngp's cx/cy are in corner-origin pixel units (centre = W/2); ours are centre-origin.
    c.cx = !std::isnan(cx_given) ? cx_given - 0.5 : 0.5 * (width - 1);
    c.cy = !std::isnan(cy_given) ? cy_given - 0.5 : 0.5 * (height - 1);
    return c;
  };

  if (!root.contains("frames") || !root["frames"].is_array() || root["frames"].empty())
    throw Error(file + ": needs a non-empty 'frames' array");
  const Json& frames = root["frames"];
  ImportPlan plan;
  std::set<std::string> names;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (options.max_views > 0 && static_cast<int>(plan.views.size()) >= options.max_views) break;
    const std::string where = file + ": frames[" + std::to_string(i) + "]";
    const Json& frame = frames[i];
    if (!frame.is_object() || !frame.contains("file_path") || !frame["file_path"].is_string())
      throw Error(where + ": needs a string 'file_path'");
    if (!frame.contains("transform_matrix") || !frame["transform_matrix"].is_array() ||
        frame["transform_matrix"].size() != 4)
      throw Error(where + ": needs a 4x4 'transform_matrix'");
    Eigen::Matrix4d world_from_cam_gl;
    for (int r = 0; r < 4; ++r) {
      const Json& row = frame["transform_matrix"][r];
      if (!row.is_array() || row.size() != 4) throw Error(where + ": transform_matrix row " + std::to_string(r) + " must have 4 numbers");
      for (int c = 0; c < 4; ++c) {
        if (!row[c].is_number()) throw Error(where + ": transform_matrix[" + std::to_string(r) + "][" + std::to_string(c) + "] is not a number (NaN?)");
        world_from_cam_gl(r, c) = row[c].get<double>();
      }
    }
    if (!world_from_cam_gl.allFinite()) throw Error(where + ": transform_matrix is not finite (NaN or Inf)");
    if ((world_from_cam_gl.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9)
      throw Error(where + ": transform_matrix's last row must be 0 0 0 1");
    const Eigen::Matrix3d rot_gl = world_from_cam_gl.topLeftCorner<3, 3>();
    std::string why;
    // The files store float32 values: orthonormal to ~1e-7. Project onto the nearest rotation.
    if (!IsRotationMatrix(rot_gl, kFileRotationTolerance, &why)) throw Error(where + ": transform_matrix rotation is not a rotation: " + why);
    const Eigen::Matrix3d rot_gl_exact = NearestRotation(rot_gl);
    const Eigen::Matrix3d world_from_cam_cv = rot_gl_exact * Eigen::Vector3d(1, -1, -1).asDiagonal();
    const Eigen::Vector3d center = world_from_cam_gl.block<3, 1>(0, 3);
    const Eigen::Matrix3d cam_from_world_rot = world_from_cam_cv.transpose();

    PlannedView view;
    view.cam_from_world = Rigid3d(Eigen::Quaterniond(cam_from_world_rot).normalized(), -(cam_from_world_rot * center));
    const std::string file_path = frame["file_path"].get<std::string>();
    RequireInside(file_path, dir, where, "file_path");
    fs::path image = dir / file_path;
    if (!image.has_extension() || !HasImageExtension(image)) image += ".png";
    view.image = image.lexically_normal();
    if (!fs::is_regular_file(view.image, ec))
      throw Error(where + ": image '" + file_path + "' not found (" + PathString(view.image) + ")");
    view.name = SanitizeName(view.image.stem().string());
    if (!names.insert(view.name).second) throw Error(where + ": view '" + view.name + "' appears twice");
    view.origin = where;
    view.mask_source = MaskSource::kAlpha;
    view.make_camera = make_camera;
    view.extra["source_image"] = file_path;
    plan.views.push_back(std::move(view));
  }
  plan.source["transforms"] = file;
  plan.source["source_units"] = "arbitrary (Blender scene units; use --world-scale for metres)";
  if (!std::isnan(angle_x)) plan.source["camera_angle_x"] = angle_x;
  plan.source["axes"] = "converted from OpenGL (x right, y up, looking down -z) to OpenCV (x right, y down, +z forward)";
  plan.source["alpha_threshold"] = options.alpha_threshold;
  plan.source["image_background"] = "RGB composited over black (alpha removed; the mask holds it)";
  return plan;
}

}  // namespace fvg::import_detail
