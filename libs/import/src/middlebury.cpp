// Middlebury multi-view stereo sets (Seitz et al. 2006): NAME_par.txt holds the number of views,
// then one line per image "imgname.png k11..k33 r11..r33 t1 t2 t3" with P = K [R | t] mapping
// world points to pixels (origin top-left, x right, y down: our convention). No silhouettes are
// shipped; the silhouette stage makes them from the photos.
#include <fstream>
#include <regex>
#include <set>

#include "fvg/core/error.h"
#include "plan.h"

namespace fvg::import_detail {

namespace fs = std::filesystem;

namespace {

fs::path FindParFile(const fs::path& input) {
  std::error_code ec;
  if (fs::is_regular_file(input, ec)) return input;
  if (!fs::is_directory(input, ec)) throw Error(PathString(input) + ": no such file or folder");
  std::vector<fs::path> found;
  for (const auto& entry : fs::directory_iterator(input)) {
    const std::string file = entry.path().filename().string();
    if (entry.is_regular_file() && file.size() > 8 && file.substr(file.size() - 8) == "_par.txt")
      found.push_back(entry.path());
  }
  if (found.empty()) throw Error(PathString(input) + ": no *_par.txt camera file in this folder");
  if (found.size() > 1)
    throw Error(PathString(input) + ": several *_par.txt files; pass the one to import as --input");
  return found.front();
}

// The upstream README states "The (tight) bounding box for the dino model is (x y z) (x y z)".
std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> ReadBoundingBox(const fs::path& readme) {
  std::error_code ec;
  if (!fs::is_regular_file(readme, ec)) return std::nullopt;
  std::ifstream in(readme);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto pos = text.find("bounding box");
  if (pos == std::string::npos) return std::nullopt;
  const std::string number = R"(\s*([-+]?[0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)\s*,?)";
  const std::regex triple("\\(" + number + number + number + "\\)");
  std::vector<Eigen::Vector3d> corners;
  const std::string rest = text.substr(pos, 400);
  for (auto it = std::sregex_iterator(rest.begin(), rest.end(), triple); it != std::sregex_iterator() && corners.size() < 2; ++it)
    corners.emplace_back(std::stod((*it)[1]), std::stod((*it)[2]), std::stod((*it)[3]));
  if (corners.size() != 2) return std::nullopt;
  return std::make_pair(corners[0].cwiseMin(corners[1]), corners[0].cwiseMax(corners[1]));
}

}  // namespace

ImportPlan PlanMiddlebury(const ImportOptions& options) {
  const fs::path par = FindParFile(options.input);
  const fs::path dir = par.parent_path();
  const std::vector<TextLine> lines = ReadTextLines(par);

  ImportPlan plan;
  std::size_t i = 0;
  while (i < lines.size() && IsBlankOrComment(lines[i].text)) ++i;
  if (i == lines.size()) throw Error(PathString(par) + ": empty camera file");
  const auto count_tokens = SplitWhitespace(lines[i].text);
  if (count_tokens.size() != 1)
    throw Error(Where(par, lines[i].number) + ": expected the number of views on the first line");
  const long declared = ParseInteger(count_tokens[0], Where(par, lines[i].number), "number of views");
  if (declared <= 0) throw Error(Where(par, lines[i].number) + ": number of views must be positive");
  ++i;

  std::set<std::string> names;
  int parsed = 0;
  for (; i < lines.size(); ++i) {
    if (IsBlankOrComment(lines[i].text)) continue;
    const std::string where = Where(par, lines[i].number);
    const auto tokens = SplitWhitespace(lines[i].text);
    if (tokens.size() != 22)
      throw Error(where + ": expected 22 fields (name, K row-major 9, R row-major 9, t 3), found " +
                  std::to_string(tokens.size()));
    ++parsed;
    double v[21];
    for (int k = 0; k < 21; ++k) v[k] = ParseFiniteDouble(tokens[k + 1], where, "field " + std::to_string(k + 2));
    Eigen::Matrix3d K, R;
    K << v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8];
    R << v[9], v[10], v[11], v[12], v[13], v[14], v[15], v[16], v[17];
    const Eigen::Vector3d t(v[18], v[19], v[20]);
    std::string why;
    if (!IsRotationMatrix(R, kFileRotationTolerance, &why)) throw Error(where + ": R is not a rotation: " + why);
    CameraIntrinsics intrinsics = IntrinsicsFromK(K, where, 1e-9);

    if (options.max_views > 0 && static_cast<int>(plan.views.size()) >= options.max_views) continue;
    const std::string image_name(tokens[0]);
    RequireInside(image_name, dir, where, "image");
    PlannedView view;
    view.name = SanitizeName(fs::path(image_name).stem().string());
    if (!names.insert(view.name).second) throw Error(where + ": view '" + view.name + "' appears twice");
    view.origin = where;
    view.image = dir / image_name;
    std::error_code ec;
    if (!fs::is_regular_file(view.image, ec))
      throw Error(where + ": image '" + image_name + "' not found (" + PathString(view.image) + ")");
    // K is kept as given; R is stored to ~7 digits, so it is replaced by the nearest rotation
    // (P changes by ~1e-6 relative, ~0.005 px on the dino).
    view.cam_from_world = Rigid3d(Eigen::Quaterniond(NearestRotation(R)).normalized(), t);
    view.extra["rotation_orthonormality_error"] = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    view.make_camera = [intrinsics](int width, int height) {
      CameraIntrinsics c = intrinsics;
      c.width = width;
      c.height = height;
      return c;
    };
    view.extra["source_image"] = image_name;
    plan.views.push_back(std::move(view));
  }
  if (parsed != declared)
    throw Error(PathString(par) + ": the first line declares " + std::to_string(declared) + " views but " +
                std::to_string(parsed) + " camera lines follow");

  plan.source["parameters_file"] = PathString(par);
  plan.source["source_units"] = "m";
  if (const auto box = ReadBoundingBox(dir / "README.txt")) {
    plan.source["bounding_box"] = {{"min", ToJson(box->first)}, {"max", ToJson(box->second)},
                                   {"from", PathString(dir / "README.txt")}};
  }
  // NAME_good_silhouette_images.txt lists the images whose silhouettes are clean.
  const std::string stem = par.filename().string().substr(0, par.filename().string().size() - 8);
  const fs::path good = dir / (stem + "_good_silhouette_images.txt");
  std::error_code ec;
  if (fs::is_regular_file(good, ec)) {
    std::set<std::string> good_names;
    for (const auto& line : ReadTextLines(good))
      for (auto token : SplitWhitespace(line.text)) good_names.insert(fs::path(std::string(token)).stem().string());
    plan.source["good_silhouette_images"] = std::vector<std::string>(good_names.begin(), good_names.end());
    for (auto& view : plan.views) view.extra["good_silhouette"] = good_names.count(view.name) > 0;
  }
  plan.source["masks"] = "none shipped: run fvg-silhouettes (upstream recipe: grey > 0.19*255, dilate 10 px, erode 7 px)";
  return plan;
}

}  // namespace fvg::import_detail
