// NeRF-synthetic scenes (Mildenhall et al. 2020): transforms_<split>.json with camera_angle_x and,
// per frame, file_path (without extension) and a 4x4 camera-to-world transform_matrix in
// OpenGL/Blender camera axes (x right, y up, camera looks down -z). Our cameras are OpenCV
// (x right, y down, +z forward): world_from_cam_cv = world_from_cam_gl * diag(1, -1, -1).
// Focal length f = 0.5 * W / tan(0.5 * camera_angle_x) (square pixels; camera_angle_y or fl_y
// when given); principal point at the image centre ((W - 1) / 2 with pixel (0,0) at the centre of
// the top-left pixel, which is where Blender puts the optical axis). Alpha is the silhouette.
//
// nerfstudio / instant-ngp files: intrinsics fl_x, fl_y, cx, cy (corner-origin pixels), w, h
// and OpenCV distortion k1 k2 p1 p2 (k3) at the top level or per frame (a frame's own value
// wins); camera_model OPENCV or PINHOLE (anything else, fisheye distortion k4 or "is_fisheye" is
// an error, never dropped); per-frame mask_path (non-zero = object) beside or instead of alpha.
// A folder as input: transforms_<split>.json, else transforms.json (nerfstudio's name).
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
  if (fs::is_directory(options.input, ec)) {
    json_path = options.input / ("transforms_" + options.nerf_split + ".json");
    if (!fs::is_regular_file(json_path, ec) && fs::is_regular_file(options.input / "transforms.json", ec))
      json_path = options.input / "transforms.json";
  }
  if (!fs::is_regular_file(json_path, ec)) {
    if (fs::is_directory(options.input, ec))
      throw Error(PathString(options.input) + ": no transforms_" + options.nerf_split + ".json or transforms.json in this folder");
    throw Error(PathString(json_path) + ": no such file");
  }
  const fs::path dir = json_path.parent_path();
  const std::string file = PathString(json_path);
  const Json root = ReadJsonFile(json_path);
  if (!root.is_object()) throw Error(file + ": expected a JSON object");

  // Camera model and fisheye flags: only the pinhole + OpenCV distortion model is supported.
  auto check_model = [&](const Json& j, const std::string& where) {
    if (j.contains("camera_model")) {
      if (!j["camera_model"].is_string()) throw Error(where + ": 'camera_model' must be a string");
      const std::string model = j["camera_model"].get<std::string>();
      if (model != "OPENCV" && model != "PINHOLE" && model != "SIMPLE_PINHOLE")
        throw Error(where + ": camera_model '" + model + "' is not supported (OPENCV or PINHOLE; fisheye and "
                    "equirectangular cameras are not)");
    }
    if (j.contains("is_fisheye") && j["is_fisheye"].is_boolean() && j["is_fisheye"].get<bool>())
      throw Error(where + ": fisheye cameras (is_fisheye) are not supported");
    const double k4 = OptionalNumber(j, "k4", where);
    if (!std::isnan(k4) && k4 != 0.0) throw Error(where + ": 'k4' (fisheye distortion) is not supported");
  };
  check_model(root, file);
  if (!std::isnan(OptionalNumber(root, "camera_angle_x", file)) &&
      !(OptionalNumber(root, "camera_angle_x", file) > 0 && OptionalNumber(root, "camera_angle_x", file) < M_PI))
    throw Error(file + ": camera_angle_x must be in (0, pi)");

  if (!root.contains("frames") || !root["frames"].is_array() || root["frames"].empty())
    throw Error(file + ": needs a non-empty 'frames' array");
  const Json& frames = root["frames"];
  ImportPlan plan;
  std::set<std::string> names;
  bool any_distortion = false, any_mask_path = false, per_frame_intrinsics = false;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (options.max_views > 0 && static_cast<int>(plan.views.size()) >= options.max_views) break;
    const std::string where = file + ": frames[" + std::to_string(i) + "]";
    const Json& frame = frames[i];
    if (!frame.is_object() || !frame.contains("file_path") || !frame["file_path"].is_string())
      throw Error(where + ": needs a string 'file_path'");
    check_model(frame, where);
    // A frame's own value, else the file's.
    auto number = [&](const char* key) {
      const double own = OptionalNumber(frame, key, where);
      if (!std::isnan(own)) {
        per_frame_intrinsics = true;
        return own;
      }
      return OptionalNumber(root, key, file);
    };
    const double angle_x = number("camera_angle_x"), angle_y = number("camera_angle_y");
    const double fl_x = number("fl_x"), fl_y = number("fl_y"), cx_given = number("cx"), cy_given = number("cy");
    const double w_given = number("w"), h_given = number("h");
    if (std::isnan(angle_x) && std::isnan(fl_x)) throw Error(where + ": needs 'camera_angle_x' or 'fl_x' (here or at the top)");
    if (!std::isnan(angle_x) && !(angle_x > 0 && angle_x < M_PI)) throw Error(where + ": camera_angle_x must be in (0, pi)");
    std::vector<double> distortion;
    {
      const double k1 = number("k1"), k2 = number("k2"), p1 = number("p1"), p2 = number("p2"), k3 = number("k3");
      auto value = [](double v) { return std::isnan(v) ? 0.0 : v; };
      if (value(k1) != 0 || value(k2) != 0 || value(p1) != 0 || value(p2) != 0 || value(k3) != 0) {
        distortion = {value(k1), value(k2), value(p1), value(p2)};
        if (value(k3) != 0) distortion.push_back(value(k3));
        any_distortion = true;
      }
    }
    const auto make_camera = [=](int width, int height) {
      if (!std::isnan(w_given) && !std::isnan(h_given) &&
          (std::lround(w_given) != width || std::lround(h_given) != height))
        throw Error(where + ": image is " + std::to_string(width) + "x" + std::to_string(height) + " but w, h say " +
                    std::to_string(std::lround(w_given)) + "x" + std::to_string(std::lround(h_given)));
      CameraIntrinsics c;
      c.width = width;
      c.height = height;
      c.fx = !std::isnan(fl_x) ? fl_x : 0.5 * width / std::tan(0.5 * angle_x);
      c.fy = !std::isnan(fl_y) ? fl_y : (!std::isnan(angle_y) ? 0.5 * height / std::tan(0.5 * angle_y) : c.fx);
      // instant-ngp's and nerfstudio's cx/cy are in corner-origin pixel units (centre = W/2); ours
      // are centre-origin.
      c.cx = !std::isnan(cx_given) ? cx_given - 0.5 : 0.5 * (width - 1);
      c.cy = !std::isnan(cy_given) ? cy_given - 0.5 : 0.5 * (height - 1);
      c.distortion = distortion;
      return c;
    };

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
    if (frame.contains("mask_path")) {
      if (!frame["mask_path"].is_string()) throw Error(where + ": 'mask_path' must be a string");
      const std::string mask_path = frame["mask_path"].get<std::string>();
      view.mask = (dir / mask_path).lexically_normal();
      if (!fs::is_regular_file(view.mask, ec))
        throw Error(where + ": mask '" + mask_path + "' not found (" + PathString(view.mask) + ")");
      view.mask_source = MaskSource::kFile;
      view.extra["source_mask"] = mask_path;
      any_mask_path = true;
    }
    view.make_camera = make_camera;
    view.extra["source_image"] = file_path;
    plan.views.push_back(std::move(view));
  }
  plan.source["transforms"] = file;
  plan.source["source_units"] = "arbitrary (scene units; use --world-scale for metres)";
  const double angle_x = OptionalNumber(root, "camera_angle_x", file);
  if (!std::isnan(angle_x)) plan.source["camera_angle_x"] = angle_x;
  plan.source["per_frame_intrinsics"] = per_frame_intrinsics;
  plan.source["distortion"] = any_distortion ? "OpenCV k1 k2 p1 p2 (k3)" : "none";
  plan.source["axes"] = "converted from OpenGL (x right, y up, looking down -z) to OpenCV (x right, y down, +z forward)";
  plan.source["masks"] = any_mask_path ? "mask_path (non-zero = object), else alpha" : "alpha";
  plan.source["alpha_threshold"] = options.alpha_threshold;
  plan.source["image_background"] = "RGB composited over black (alpha removed; the mask holds it)";
  return plan;
}

}  // namespace fvg::import_detail
