// COLMAP text models (https://colmap.github.io/format.html):
//   cameras.txt: CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]
//   images.txt : IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME   (cam_from_world)
//                POINTS2D[] as (X, Y, POINT3D_ID)                (the next line; skipped)
// COLMAP puts the image origin at the top-left CORNER (the first pixel's centre is (0.5, 0.5));
// ours is the first pixel's centre, so cx = cx_colmap - 0.5, cy = cy_colmap - 0.5.
// Models: SIMPLE_PINHOLE f cx cy; PINHOLE fx fy cx cy; SIMPLE_RADIAL f cx cy k;
// RADIAL f cx cy k1 k2; OPENCV fx fy cx cy k1 k2 p1 p2; FULL_OPENCV fx fy cx cy k1 k2 p1 p2 k3 k4 k5 k6.
#include <charconv>
#include <map>
#include <set>

#include "fvg/core/error.h"
#include "plan.h"

namespace fvg::import_detail {

namespace fs = std::filesystem;

namespace {

struct ColmapCamera {
  CameraIntrinsics intrinsics;
  std::string model;
};

std::map<long, ColmapCamera> ReadCameras(const fs::path& path) {
  std::map<long, ColmapCamera> cameras;
  for (const TextLine& line : ReadTextLines(path)) {
    if (IsBlankOrComment(line.text)) continue;
    const std::string where = Where(path, line.number);
    const auto tokens = SplitWhitespace(line.text);
    if (tokens.size() < 4) throw Error(where + ": expected CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]");
    const long id = ParseInteger(tokens[0], where, "CAMERA_ID");
    ColmapCamera camera;
    camera.model = std::string(tokens[1]);
    CameraIntrinsics& c = camera.intrinsics;
    const long width = ParseInteger(tokens[2], where, "WIDTH"), height = ParseInteger(tokens[3], where, "HEIGHT");
    if (width <= 0 || height <= 0 || width > 1 << 20 || height > 1 << 20)
      throw Error(where + ": WIDTH and HEIGHT must be positive");
    c.width = static_cast<int>(width);
    c.height = static_cast<int>(height);
    std::vector<double> p;
    for (std::size_t k = 4; k < tokens.size(); ++k)
      p.push_back(ParseFiniteDouble(tokens[k], where, "parameter " + std::to_string(k - 3)));
    const auto need = [&](std::size_t n, const char* names) {
      if (p.size() != n)
        throw Error(where + ": camera model " + camera.model + " needs " + std::to_string(n) + " parameters (" +
                    names + "), found " + std::to_string(p.size()));
    };
    if (camera.model == "SIMPLE_PINHOLE") {
      need(3, "f cx cy");
      c.fx = c.fy = p[0], c.cx = p[1], c.cy = p[2];
    } else if (camera.model == "PINHOLE") {
      need(4, "fx fy cx cy");
      c.fx = p[0], c.fy = p[1], c.cx = p[2], c.cy = p[3];
    } else if (camera.model == "SIMPLE_RADIAL") {
      need(4, "f cx cy k");
      c.fx = c.fy = p[0], c.cx = p[1], c.cy = p[2];
      c.distortion = {p[3], 0, 0, 0};
    } else if (camera.model == "RADIAL") {
      need(5, "f cx cy k1 k2");
      c.fx = c.fy = p[0], c.cx = p[1], c.cy = p[2];
      c.distortion = {p[3], p[4], 0, 0};
    } else if (camera.model == "OPENCV") {
      need(8, "fx fy cx cy k1 k2 p1 p2");
      c.fx = p[0], c.fy = p[1], c.cx = p[2], c.cy = p[3];
      c.distortion = {p[4], p[5], p[6], p[7]};
    } else if (camera.model == "FULL_OPENCV") {
      need(12, "fx fy cx cy k1 k2 p1 p2 k3 k4 k5 k6");
      c.fx = p[0], c.fy = p[1], c.cx = p[2], c.cy = p[3];
      c.distortion = {p[4], p[5], p[6], p[7], p[8], p[9], p[10], p[11]};
    } else {
      throw Error(where + ": camera model '" + camera.model +
                  "' is not supported (SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, FULL_OPENCV)");
    }
    c.cx -= 0.5;
    c.cy -= 0.5;
    std::string why;
    if (!c.IsValid(&why)) throw Error(where + ": " + why);
    if (!cameras.emplace(id, camera).second) throw Error(where + ": CAMERA_ID " + std::to_string(id) + " appears twice");
  }
  if (cameras.empty()) throw Error(PathString(path) + ": no cameras");
  return cameras;
}

fs::path FindImageDir(const ImportOptions& options, const fs::path& model_dir) {
  std::error_code ec;
  if (!options.image_dir.empty()) {
    if (!fs::is_directory(options.image_dir, ec)) throw Error(PathString(options.image_dir) + ": image folder not found");
    return options.image_dir;
  }
  // COLMAP projects: PROJECT/images beside PROJECT/sparse/0 (or the model folder itself).
  for (const fs::path& candidate : {model_dir / "images", model_dir.parent_path() / "images",
                                    model_dir.parent_path().parent_path() / "images", model_dir})
    if (fs::is_directory(candidate, ec)) return candidate;
  return model_dir;
}

}  // namespace

ImportPlan PlanColmap(const ImportOptions& options) {
  std::error_code ec;
  const fs::path model_dir = fs::is_directory(options.input, ec) ? options.input : options.input.parent_path();
  const fs::path cameras_path = model_dir / "cameras.txt", images_path = model_dir / "images.txt";
  if (!fs::is_regular_file(cameras_path, ec) || !fs::is_regular_file(images_path, ec)) {
    if (fs::is_regular_file(model_dir / "cameras.bin", ec))
      throw Error(PathString(model_dir) + ": binary COLMAP model; convert it with "
                  "'colmap model_converter --output_type TXT'");
    throw Error(PathString(model_dir) + ": needs cameras.txt and images.txt (a COLMAP text model)");
  }
  const auto cameras = ReadCameras(cameras_path);
  const fs::path image_dir = FindImageDir(options, model_dir);
  if (!options.mask_dir.empty() && !fs::is_directory(options.mask_dir, ec))
    throw Error(PathString(options.mask_dir) + ": mask folder not found");

  ImportPlan plan;
  std::set<std::string> names;
  const std::vector<TextLine> lines = ReadTextLines(images_path);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    // As COLMAP's reader: blank/comment lines are skipped before an image line; the line after
    // it holds the image's 2-D points (possibly empty) and is skipped whatever it contains.
    if (IsBlankOrComment(lines[i].text)) continue;
    const std::string where = Where(images_path, lines[i].number);
    const auto tokens = SplitWhitespace(lines[i].text);
    ++i;  // POINTS2D line
    // It holds (X, Y, POINT3D_ID) triples: an image line (10 fields) there means it was left
    // out, and skipping it would silently drop the next image.
    if (i < lines.size()) {
      const auto points = SplitWhitespace(lines[i].text);
      bool numbers = points.size() % 3 == 0;
      for (std::size_t k = 0; numbers && k < points.size(); ++k) {
        double value = 0;
        const auto* end = points[k].data() + points[k].size();
        const auto parsed = std::from_chars(points[k].data(), end, value);
        numbers = parsed.ec == std::errc() && parsed.ptr == end;
      }
      if (!numbers && !IsBlankOrComment(lines[i].text))
        throw Error(Where(images_path, lines[i].number) + ": expected the POINTS2D line of the image on line " +
                    std::to_string(lines[i - 1].number) +
                    " (X Y POINT3D_ID triples, or empty): every image takes two lines in images.txt");
    }
    if (tokens.size() != 10)
      throw Error(where + ": expected IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME, found " +
                  std::to_string(tokens.size()) + " fields");
    ParseInteger(tokens[0], where, "IMAGE_ID");
    double v[7];
    static const char* kNames[7] = {"QW", "QX", "QY", "QZ", "TX", "TY", "TZ"};
    for (int k = 0; k < 7; ++k) v[k] = ParseFiniteDouble(tokens[k + 1], where, kNames[k]);
    const Eigen::Quaterniond q(v[0], v[1], v[2], v[3]);
    if (std::abs(q.norm() - 1.0) > 1e-4)
      throw Error(where + ": QW QX QY QZ is not a rotation (quaternion norm " + std::to_string(q.norm()) + ")");
    const long camera_id = ParseInteger(tokens[8], where, "CAMERA_ID");
    const auto camera = cameras.find(camera_id);
    if (camera == cameras.end())
      throw Error(where + ": CAMERA_ID " + std::to_string(camera_id) + " is not in " + PathString(cameras_path));
    if (options.max_views > 0 && static_cast<int>(plan.views.size()) >= options.max_views) continue;

    const std::string image_name(tokens[9]);
    RequireInside(image_name, image_dir, where, "image");
    PlannedView view;
    view.name = SanitizeName(fs::path(image_name).replace_extension().string());
    if (!names.insert(view.name).second) throw Error(where + ": image '" + image_name + "' appears twice");
    view.origin = where;
    view.image = image_dir / image_name;
    if (!fs::is_regular_file(view.image, ec))
      throw Error(where + ": image '" + image_name + "' not found in " + PathString(image_dir));
    if (!options.mask_dir.empty()) {
      view.mask = FindMask(options.mask_dir, image_name);
      if (view.mask.empty())
        throw Error(where + ": no mask for '" + image_name + "' in " + PathString(options.mask_dir) +
                    " (expected " + image_name + ".png or " + image_name + ")");
      view.mask_source = MaskSource::kFile;
    }
    view.cam_from_world = Rigid3d(q.normalized(), Eigen::Vector3d(v[4], v[5], v[6]));
    const CameraIntrinsics intrinsics = camera->second.intrinsics;
    view.make_camera = [intrinsics, where](int width, int height) {
      if (width != intrinsics.width || height != intrinsics.height)
        throw Error(where + ": image is " + std::to_string(width) + "x" + std::to_string(height) +
                    " but its camera says " + std::to_string(intrinsics.width) + "x" + std::to_string(intrinsics.height));
      return intrinsics;
    };
    view.extra["source_image"] = image_name;
    view.extra["colmap_camera_id"] = camera_id;
    view.extra["colmap_model"] = camera->second.model;
    plan.views.push_back(std::move(view));
  }
  if (plan.views.empty()) throw Error(PathString(images_path) + ": no images");
  plan.source["model"] = PathString(model_dir);
  plan.source["images"] = PathString(image_dir);
  if (!options.mask_dir.empty()) plan.source["masks"] = PathString(options.mask_dir);
  plan.source["principal_point"] = "COLMAP cx, cy (corner origin) minus 0.5";
  return plan;
}

}  // namespace fvg::import_detail
