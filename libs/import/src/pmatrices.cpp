// Plain 3x4 projection matrices P = K [R | t] (world to pixels, pixel (0,0) at the centre of the
// top-left pixel), decomposed with fvg::DecomposeProjectionMatrix. Two layouts:
//   * a folder of NAME.txt (or NAME.P, VGG style with an optional "CONTOUR" first line) files,
//     each 3 lines of 4 numbers; the image is NAME.<png|jpg|...> in --image-dir, DIR/images or DIR;
//   * one list file with a line "NAME p11 p12 ... p34" per view; NAME is the image file name
//     (relative to --image-dir or the list's folder; the extension may be left out).
#include <algorithm>
#include <set>

#include "fvg/core/error.h"
#include "plan.h"

namespace fvg::import_detail {

namespace fs = std::filesystem;

namespace {

struct MatrixEntry {
  std::string name;    // image name as written (list) or the matrix file's stem (folder)
  std::string origin;  // file:line
  Eigen::Matrix<double, 3, 4> P;
};

MatrixEntry ReadMatrixFile(const fs::path& path) {
  MatrixEntry entry;
  entry.name = path.stem().string();
  std::vector<double> values;
  int first_line = 0;
  bool seen_content = false;
  for (const TextLine& line : ReadTextLines(path)) {
    if (IsBlankOrComment(line.text)) continue;
    const std::string where = Where(path, line.number);
    const auto tokens = SplitWhitespace(line.text);
    if (!seen_content && tokens.size() == 1 && tokens[0] == "CONTOUR") {
      seen_content = true;
      continue;
    }
    seen_content = true;
    if (first_line == 0) first_line = line.number;
    if (tokens.size() != 4 || values.size() >= 12)
      throw Error(where + ": expected 3 lines of 4 numbers (a 3x4 projection matrix)");
    for (std::size_t k = 0; k < 4; ++k)
      values.push_back(ParseFiniteDouble(tokens[k], where, "P(" + std::to_string(values.size() / 4 + 1) + "," + std::to_string(k + 1) + ")"));
  }
  if (values.size() != 12) throw Error(PathString(path) + ": expected 3 lines of 4 numbers, found " + std::to_string(values.size()) + " numbers");
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) entry.P(r, c) = values[r * 4 + c];
  entry.origin = Where(path, first_line);
  return entry;
}

std::vector<MatrixEntry> ReadListFile(const fs::path& path) {
  std::vector<MatrixEntry> entries;
  for (const TextLine& line : ReadTextLines(path)) {
    if (IsBlankOrComment(line.text)) continue;
    const std::string where = Where(path, line.number);
    const auto tokens = SplitWhitespace(line.text);
    if (tokens.size() != 13) throw Error(where + ": expected NAME p11 p12 ... p34 (13 fields), found " + std::to_string(tokens.size()));
    MatrixEntry entry;
    entry.name = std::string(tokens[0]);
    entry.origin = where;
    static const char* kNames[12] = {"p11", "p12", "p13", "p14", "p21", "p22",
                                     "p23", "p24", "p31", "p32", "p33", "p34"};
    for (int k = 0; k < 12; ++k) entry.P(k / 4, k % 4) = ParseFiniteDouble(tokens[k + 1], where, kNames[k]);
    entries.push_back(entry);
  }
  if (entries.empty()) throw Error(PathString(path) + ": no projection matrices");
  return entries;
}

bool IsMatrixFile(const fs::path& path) {
  const std::string ext = path.extension().string();
  std::string stem = path.stem().string();
  std::transform(stem.begin(), stem.end(), stem.begin(), ::tolower);
  return (ext == ".txt" || ext == ".P") && stem.rfind("readme", 0) != 0 && stem.rfind("license", 0) != 0;
}

}  // namespace

ImportPlan PlanPMatrices(const ImportOptions& options) {
  std::error_code ec;
  std::vector<MatrixEntry> entries;
  fs::path base_dir;
  if (fs::is_directory(options.input, ec)) {
    base_dir = options.input;
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(options.input))
      if (entry.is_regular_file() && IsMatrixFile(entry.path())) files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    if (files.empty()) throw Error(PathString(options.input) + ": no NAME.txt / NAME.P projection matrix files");
    for (const auto& file : files) entries.push_back(ReadMatrixFile(file));
  } else if (fs::is_regular_file(options.input, ec)) {
    base_dir = options.input.parent_path();
    entries = ReadListFile(options.input);
  } else {
    throw Error(PathString(options.input) + ": no such file or folder");
  }
  fs::path image_dir = options.image_dir;
  if (image_dir.empty()) image_dir = fs::is_directory(base_dir / "images", ec) ? base_dir / "images" : base_dir;
  if (!fs::is_directory(image_dir, ec)) throw Error(PathString(image_dir) + ": image folder not found");
  if (!options.mask_dir.empty() && !fs::is_directory(options.mask_dir, ec))
    throw Error(PathString(options.mask_dir) + ": mask folder not found");

  ImportPlan plan;
  std::set<std::string> names;
  for (const MatrixEntry& entry : entries) {
    PlannedView view;
    CameraIntrinsics intrinsics;
    CameraFromProjection(entry.P, entry.origin, &intrinsics, &view.cam_from_world, &view.extra);
    if (options.max_views > 0 && static_cast<int>(plan.views.size()) >= options.max_views) continue;
    RequireInside(entry.name, image_dir, entry.origin, "image");
    view.image = FindImage(image_dir, entry.name);
    if (view.image.empty())
      throw Error(entry.origin + ": image '" + entry.name + "' not found in " + PathString(image_dir));
    view.name = SanitizeName(fs::path(entry.name).stem().string());
    if (!names.insert(view.name).second) throw Error(entry.origin + ": view '" + view.name + "' appears twice");
    view.origin = entry.origin;
    if (!options.mask_dir.empty()) {
      const std::string image_name = view.image.filename().string();
      view.mask = FindMask(options.mask_dir, image_name);
      if (view.mask.empty()) view.mask = FindMask(options.mask_dir, view.name);
      if (view.mask.empty())
        throw Error(entry.origin + ": no mask for '" + image_name + "' in " + PathString(options.mask_dir));
      view.mask_source = MaskSource::kFile;
    }
    view.make_camera = [intrinsics](int width, int height) {
      CameraIntrinsics c = intrinsics;
      c.width = width;
      c.height = height;
      return c;
    };
    view.extra["source_image"] = view.image.filename().string();
    plan.views.push_back(std::move(view));
  }
  plan.source["matrices"] = PathString(options.input);
  plan.source["images"] = PathString(image_dir);
  if (!options.mask_dir.empty()) plan.source["masks"] = PathString(options.mask_dir);
  return plan;
}

}  // namespace fvg::import_detail
