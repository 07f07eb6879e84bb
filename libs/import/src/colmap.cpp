// COLMAP models (https://colmap.github.io/format.html), text or binary:
//   cameras.txt: CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]
//   images.txt : IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME   (cam_from_world)
//                POINTS2D[] as (X, Y, POINT3D_ID)                (the next line; skipped)
//   cameras.bin: uint64 count; per camera int32 CAMERA_ID, int32 MODEL_ID, uint64 WIDTH, uint64 HEIGHT,
//                double PARAMS[n(MODEL)]                          (little endian)
//   images.bin : uint64 count; per image int32 IMAGE_ID, double QW QX QY QZ TX TY TZ, int32 CAMERA_ID,
//                NAME (NUL-terminated), uint64 N, N x (double X, double Y, int64 POINT3D_ID) (skipped)
// A folder with both uses the text files (the ones a user edits).
// COLMAP puts the image origin at the top-left CORNER (the first pixel's centre is (0.5, 0.5));
// ours is the first pixel's centre, so cx = cx_colmap - 0.5, cy = cy_colmap - 0.5.
// Models: SIMPLE_PINHOLE f cx cy; PINHOLE fx fy cx cy; SIMPLE_RADIAL f cx cy k;
// RADIAL f cx cy k1 k2; OPENCV fx fy cx cy k1 k2 p1 p2; FULL_OPENCV fx fy cx cy k1 k2 p1 p2 k3 k4 k5 k6.
#include <charconv>
#include <cmath>
#include <cstring>
#include <iterator>
#include <map>
#include <set>
#include <type_traits>

#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "plan.h"

namespace fvg::import_detail {

namespace fs = std::filesystem;

namespace {

struct ColmapCamera {
  CameraIntrinsics intrinsics;
  std::string model;
};

struct ColmapImage {
  long id = 0;
  double q[4] = {1, 0, 0, 0};  // QW QX QY QZ
  double t[3] = {0, 0, 0};
  long camera_id = 0;
  std::string name;
  std::string where;  // file:line or file: image #k
};

// COLMAP's model ids (colmap/sensor/models.h) and their parameter counts.
struct ModelInfo {
  const char* name;
  int params;
};
constexpr ModelInfo kModels[] = {{"SIMPLE_PINHOLE", 3}, {"PINHOLE", 4},         {"SIMPLE_RADIAL", 4},
                                 {"RADIAL", 5},         {"OPENCV", 8},          {"OPENCV_FISHEYE", 8},
                                 {"FULL_OPENCV", 12},   {"FOV", 5},             {"SIMPLE_RADIAL_FISHEYE", 4},
                                 {"RADIAL_FISHEYE", 5}, {"THIN_PRISM_FISHEYE", 12}, {"RAD_TAN_THIN_PRISM_FISHEYE", 16}};

// Our intrinsics from a COLMAP model; unsupported models are an error.
ColmapCamera MakeCamera(const std::string& model, long width, long height, const std::vector<double>& p,
                        const std::string& where) {
  ColmapCamera camera;
  camera.model = model;
  CameraIntrinsics& c = camera.intrinsics;
  if (width <= 0 || height <= 0 || width > 1 << 20 || height > 1 << 20)
    throw Error(where + ": WIDTH and HEIGHT must be positive");
  c.width = static_cast<int>(width);
  c.height = static_cast<int>(height);
  const auto need = [&](std::size_t n, const char* names) {
    if (p.size() != n)
      throw Error(where + ": camera model " + model + " needs " + std::to_string(n) + " parameters (" + names +
                  "), found " + std::to_string(p.size()));
  };
  if (model == "SIMPLE_PINHOLE") {
    need(3, "f cx cy");
    c.fx = c.fy = p[0], c.cx = p[1], c.cy = p[2];
  } else if (model == "PINHOLE") {
    need(4, "fx fy cx cy");
    c.fx = p[0], c.fy = p[1], c.cx = p[2], c.cy = p[3];
  } else if (model == "SIMPLE_RADIAL") {
    need(4, "f cx cy k");
    c.fx = c.fy = p[0], c.cx = p[1], c.cy = p[2];
    c.distortion = {p[3], 0, 0, 0};
  } else if (model == "RADIAL") {
    need(5, "f cx cy k1 k2");
    c.fx = c.fy = p[0], c.cx = p[1], c.cy = p[2];
    c.distortion = {p[3], p[4], 0, 0};
  } else if (model == "OPENCV") {
    need(8, "fx fy cx cy k1 k2 p1 p2");
    c.fx = p[0], c.fy = p[1], c.cx = p[2], c.cy = p[3];
    c.distortion = {p[4], p[5], p[6], p[7]};
  } else if (model == "FULL_OPENCV") {
    need(12, "fx fy cx cy k1 k2 p1 p2 k3 k4 k5 k6");
    c.fx = p[0], c.fy = p[1], c.cx = p[2], c.cy = p[3];
    c.distortion = {p[4], p[5], p[6], p[7], p[8], p[9], p[10], p[11]};
  } else {
    throw Error(where + ": camera model '" + model +
                "' is not supported (SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, FULL_OPENCV)");
  }
  for (double v : p)
    if (!std::isfinite(v)) throw Error(where + ": camera parameters are not finite (NaN or Inf)");
  c.cx -= 0.5;
  c.cy -= 0.5;
  std::string why;
  if (!c.IsValid(&why)) throw Error(where + ": " + why);
  return camera;
}

std::map<long, ColmapCamera> ReadCamerasText(const fs::path& path) {
  std::map<long, ColmapCamera> cameras;
  for (const TextLine& line : ReadTextLines(path)) {
    if (IsBlankOrComment(line.text)) continue;
    const std::string where = Where(path, line.number);
    const auto tokens = SplitWhitespace(line.text);
    if (tokens.size() < 4) throw Error(where + ": expected CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]");
    const long id = ParseInteger(tokens[0], where, "CAMERA_ID");
    const long width = ParseInteger(tokens[2], where, "WIDTH"), height = ParseInteger(tokens[3], where, "HEIGHT");
    std::vector<double> p;
    for (std::size_t k = 4; k < tokens.size(); ++k)
      p.push_back(ParseFiniteDouble(tokens[k], where, "parameter " + std::to_string(k - 3)));
    if (!cameras.emplace(id, MakeCamera(std::string(tokens[1]), width, height, p, where)).second)
      throw Error(where + ": CAMERA_ID " + std::to_string(id) + " appears twice");
  }
  if (cameras.empty()) throw Error(PathString(path) + ": no cameras");
  return cameras;
}

std::vector<ColmapImage> ReadImagesText(const fs::path& path) {
  std::vector<ColmapImage> images;
  const std::vector<TextLine> lines = ReadTextLines(path);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    // As COLMAP's reader: blank/comment lines are skipped before an image line; the line after
    // it holds the image's 2-D points (possibly empty) and is skipped whatever it contains.
    if (IsBlankOrComment(lines[i].text)) continue;
    ColmapImage image;
    image.where = Where(path, lines[i].number);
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
        throw Error(Where(path, lines[i].number) + ": expected the POINTS2D line of the image on line " +
                    std::to_string(lines[i - 1].number) +
                    " (X Y POINT3D_ID triples, or empty): every image takes two lines in images.txt");
    }
    if (tokens.size() != 10)
      throw Error(image.where + ": expected IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME, found " +
                  std::to_string(tokens.size()) + " fields");
    image.id = ParseInteger(tokens[0], image.where, "IMAGE_ID");
    static const char* kNames[7] = {"QW", "QX", "QY", "QZ", "TX", "TY", "TZ"};
    for (int k = 0; k < 4; ++k) image.q[k] = ParseFiniteDouble(tokens[k + 1], image.where, kNames[k]);
    for (int k = 0; k < 3; ++k) image.t[k] = ParseFiniteDouble(tokens[k + 5], image.where, kNames[k + 4]);
    image.camera_id = ParseInteger(tokens[8], image.where, "CAMERA_ID");
    image.name = std::string(tokens[9]);
    images.push_back(std::move(image));
  }
  if (images.empty()) throw Error(PathString(path) + ": no images");
  return images;
}

// Little-endian reader over a whole binary file; every read is bounds-checked.
class BinaryReader {
 public:
  // ReadFile: a regular file within the input size limit.
  explicit BinaryReader(const fs::path& path) : path_(PathString(path)), data_(ReadFile(path)) {}
  template <typename T>
  T Read(const std::string& what) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (data_.size() - offset_ < sizeof(T))
      throw Error(path_ + ": truncated at byte " + std::to_string(offset_) + " (reading " + what + ")");
    T value;
    std::memcpy(&value, data_.data() + offset_, sizeof(T));  // x86-64 and ARM are little endian
    offset_ += sizeof(T);
    return value;
  }
  std::string ReadString(const std::string& what) {
    const std::size_t end = data_.find('\0', offset_);
    if (end == std::string::npos)
      throw Error(path_ + ": truncated at byte " + std::to_string(offset_) + " (" + what + " has no terminating NUL)");
    std::string s = data_.substr(offset_, end - offset_);
    offset_ = end + 1;
    return s;
  }
  void Skip(std::uint64_t bytes, const std::string& what) {
    if (bytes > data_.size() - offset_)
      throw Error(path_ + ": truncated at byte " + std::to_string(offset_) + " (skipping " + what + ")");
    offset_ += bytes;
  }
  std::size_t Remaining() const { return data_.size() - offset_; }
  std::size_t Offset() const { return offset_; }
  const std::string& Path() const { return path_; }

 private:
  std::string path_;
  std::string data_;
  std::size_t offset_ = 0;
};

std::map<long, ColmapCamera> ReadCamerasBinary(const fs::path& path) {
  BinaryReader in(path);
  const std::uint64_t count = in.Read<std::uint64_t>("the number of cameras");
  // Each camera takes at least 24 bytes: a count beyond that is a corrupt header.
  if (count > in.Remaining() / 24) throw Error(in.Path() + ": header says " + std::to_string(count) + " cameras, more than the file holds");
  std::map<long, ColmapCamera> cameras;
  for (std::uint64_t k = 0; k < count; ++k) {
    const std::string where = in.Path() + ": camera #" + std::to_string(k + 1);
    const long id = in.Read<std::int32_t>("CAMERA_ID");
    const std::int32_t model_id = in.Read<std::int32_t>("MODEL_ID");
    const std::uint64_t width = in.Read<std::uint64_t>("WIDTH"), height = in.Read<std::uint64_t>("HEIGHT");
    if (model_id < 0 || model_id >= static_cast<int>(std::size(kModels)))
      throw Error(where + ": unknown camera MODEL_ID " + std::to_string(model_id));
    const ModelInfo& model = kModels[model_id];
    std::vector<double> p(model.params);
    for (double& v : p) v = in.Read<double>("camera parameters");
    if (width > (1u << 20) || height > (1u << 20)) throw Error(where + ": WIDTH and HEIGHT must be positive");
    if (!cameras.emplace(id, MakeCamera(model.name, static_cast<long>(width), static_cast<long>(height), p, where)).second)
      throw Error(where + ": CAMERA_ID " + std::to_string(id) + " appears twice");
  }
  if (in.Remaining() != 0)
    throw Error(in.Path() + ": " + std::to_string(in.Remaining()) + " bytes after the last camera (not a cameras.bin?)");
  if (cameras.empty()) throw Error(in.Path() + ": no cameras");
  return cameras;
}

std::vector<ColmapImage> ReadImagesBinary(const fs::path& path) {
  BinaryReader in(path);
  const std::uint64_t count = in.Read<std::uint64_t>("the number of images");
  if (count > in.Remaining() / 73) throw Error(in.Path() + ": header says " + std::to_string(count) + " images, more than the file holds");
  std::vector<ColmapImage> images;
  for (std::uint64_t k = 0; k < count; ++k) {
    ColmapImage image;
    image.where = in.Path() + ": image #" + std::to_string(k + 1);
    image.id = in.Read<std::int32_t>("IMAGE_ID");
    for (double& v : image.q) v = in.Read<double>("QW QX QY QZ");
    for (double& v : image.t) v = in.Read<double>("TX TY TZ");
    image.camera_id = in.Read<std::int32_t>("CAMERA_ID");
    image.name = in.ReadString("NAME");
    if (image.name.empty()) throw Error(image.where + ": empty image NAME");
    image.where += " ('" + image.name + "')";
    for (double v : image.q)
      if (!std::isfinite(v)) throw Error(image.where + ": QW QX QY QZ is not finite (NaN or Inf)");
    for (double v : image.t)
      if (!std::isfinite(v)) throw Error(image.where + ": TX TY TZ is not finite (NaN or Inf)");
    const std::uint64_t points = in.Read<std::uint64_t>("the number of 2-D points");
    if (points > in.Remaining() / 24) throw Error(image.where + ": " + std::to_string(points) + " 2-D points, more than the file holds");
    in.Skip(points * 24, "2-D points");
    images.push_back(std::move(image));
  }
  if (in.Remaining() != 0)
    throw Error(in.Path() + ": " + std::to_string(in.Remaining()) + " bytes after the last image (not an images.bin?)");
  if (images.empty()) throw Error(in.Path() + ": no images");
  return images;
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
  const bool text = fs::is_regular_file(model_dir / "cameras.txt", ec) && fs::is_regular_file(model_dir / "images.txt", ec);
  const bool binary = fs::is_regular_file(model_dir / "cameras.bin", ec) && fs::is_regular_file(model_dir / "images.bin", ec);
  // An explicit file as --input chooses the format.
  bool use_binary = !text && binary;
  if (fs::is_regular_file(options.input, ec)) {
    const std::string ext = options.input.extension().string();
    if (ext == ".bin") use_binary = true;
    if (ext == ".txt") use_binary = false;
  }
  if (use_binary ? !binary : !text) {
    if (fs::is_regular_file(model_dir / "cameras.txt", ec) || fs::is_regular_file(model_dir / "cameras.bin", ec))
      throw Error(PathString(model_dir) + ": needs both cameras and images of one format (cameras.txt + images.txt, or "
                  "cameras.bin + images.bin)");
    throw Error(PathString(model_dir) + ": needs cameras.txt and images.txt, or cameras.bin and images.bin (a COLMAP model)");
  }
  const fs::path cameras_path = model_dir / (use_binary ? "cameras.bin" : "cameras.txt");
  const fs::path images_path = model_dir / (use_binary ? "images.bin" : "images.txt");
  const auto cameras = use_binary ? ReadCamerasBinary(cameras_path) : ReadCamerasText(cameras_path);
  const std::vector<ColmapImage> images = use_binary ? ReadImagesBinary(images_path) : ReadImagesText(images_path);
  const fs::path image_dir = FindImageDir(options, model_dir);
  if (!options.mask_dir.empty() && !fs::is_directory(options.mask_dir, ec))
    throw Error(PathString(options.mask_dir) + ": mask folder not found");

  ImportPlan plan;
  std::set<std::string> names;
  std::set<long> ids;
  for (const ColmapImage& image : images) {
    const std::string& where = image.where;
    if (!ids.insert(image.id).second) throw Error(where + ": IMAGE_ID " + std::to_string(image.id) + " appears twice");
    const Eigen::Quaterniond q(image.q[0], image.q[1], image.q[2], image.q[3]);
    if (std::abs(q.norm() - 1.0) > 1e-4)
      throw Error(where + ": QW QX QY QZ is not a rotation (quaternion norm " + std::to_string(q.norm()) + ")");
    const auto camera = cameras.find(image.camera_id);
    if (camera == cameras.end())
      throw Error(where + ": CAMERA_ID " + std::to_string(image.camera_id) + " is not in " + PathString(cameras_path));
    if (options.max_views > 0 && static_cast<int>(plan.views.size()) >= options.max_views) continue;

    const std::string& image_name = image.name;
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
    view.cam_from_world = Rigid3d(q.normalized(), Eigen::Vector3d(image.t[0], image.t[1], image.t[2]));
    const CameraIntrinsics intrinsics = camera->second.intrinsics;
    view.make_camera = [intrinsics, where](int width, int height) {
      if (width != intrinsics.width || height != intrinsics.height)
        throw Error(where + ": image is " + std::to_string(width) + "x" + std::to_string(height) +
                    " but its camera says " + std::to_string(intrinsics.width) + "x" + std::to_string(intrinsics.height));
      return intrinsics;
    };
    view.extra["source_image"] = image_name;
    view.extra["colmap_image_id"] = image.id;
    view.extra["colmap_camera_id"] = image.camera_id;
    view.extra["colmap_model"] = camera->second.model;
    plan.views.push_back(std::move(view));
  }
  if (plan.views.empty()) throw Error(PathString(images_path) + ": no images");
  plan.source["model"] = PathString(model_dir);
  plan.source["model_format"] = use_binary ? "binary" : (binary ? "text (a binary model is beside it)" : "text");
  plan.source["images"] = PathString(image_dir);
  if (!options.mask_dir.empty()) plan.source["masks"] = PathString(options.mask_dir);
  plan.source["principal_point"] = "COLMAP cx, cy (corner origin) minus 0.5";
  return plan;
}

}  // namespace fvg::import_detail
