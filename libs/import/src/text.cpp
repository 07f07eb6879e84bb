// Shared helpers of the readers: numbered lines, strict number parsing, file look-ups, and
// K/P conversions with the checks every format needs.
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "plan.h"

namespace fvg::import_detail {

namespace fs = std::filesystem;

std::string PathString(const fs::path& p) { return p.string(); }

std::vector<TextLine> ReadTextLines(const fs::path& path) {
  const std::string text = ReadFile(path);  // regular files only, size limit
  std::vector<TextLine> lines;
  std::size_t start = 0;
  int number = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (number == std::numeric_limits<int>::max()) throw Error(PathString(path) + ": too many lines");
    lines.push_back({++number, std::move(line)});
    start = end + 1;
  }
  return lines;
}

void RequireInside(const std::string& name, const fs::path& folder, const std::string& where, const std::string& what) {
  std::string why;
  if (!IsConfinedRelativePath(fs::path(name).lexically_normal().generic_string(), &why) ||
      !IsConfinedRelativePath(name, &why))
    throw Error(where + ": " + what + " '" + name + "' " + why + "; it must lie inside " + PathString(folder));
}

bool IsBlankOrComment(std::string_view line) {
  const auto pos = line.find_first_not_of(" \t");
  return pos == std::string_view::npos || line[pos] == '#';
}

std::vector<std::string_view> SplitWhitespace(std::string_view line) {
  std::vector<std::string_view> tokens;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == ',')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != ',') ++j;
    if (j > i) tokens.push_back(line.substr(i, j - i));
    i = j;
  }
  return tokens;
}

std::string Where(const fs::path& file, int line) {
  return PathString(file) + ":" + std::to_string(line);
}

double ParseFiniteDouble(std::string_view token, const std::string& where, const std::string& what) {
  double value = 0;
  const char* begin = token.data();
  const char* end = token.data() + token.size();
  if (!token.empty() && *begin == '+') ++begin;  // from_chars rejects a leading '+'
  const auto result = std::from_chars(begin, end, value);
  if (result.ec != std::errc() || result.ptr != end)
    throw Error(where + ": " + what + ": '" + std::string(token) + "' is not a number");
  if (!std::isfinite(value))
    throw Error(where + ": " + what + ": '" + std::string(token) + "' is not finite (NaN or Inf)");
  return value;
}

long ParseInteger(std::string_view token, const std::string& where, const std::string& what) {
  long value = 0;
  const auto result = std::from_chars(token.data(), token.data() + token.size(), value);
  if (result.ec != std::errc() || result.ptr != token.data() + token.size())
    throw Error(where + ": " + what + ": '" + std::string(token) + "' is not an integer");
  return value;
}

namespace {
constexpr std::array<const char*, 10> kImageExtensions = {".png", ".jpg", ".jpeg", ".JPG", ".PNG",
                                                          ".JPEG", ".ppm", ".bmp", ".tif", ".tiff"};
}

bool HasImageExtension(const fs::path& path) {
  const std::string ext = path.extension().string();
  return std::find(kImageExtensions.begin(), kImageExtensions.end(), ext) != kImageExtensions.end();
}

fs::path FindImage(const fs::path& dir, const std::string& name) {
  const fs::path direct = dir / name;
  std::error_code ec;
  if (fs::is_regular_file(direct, ec)) return direct;
  const fs::path stem = HasImageExtension(fs::path(name)) ? fs::path(name).replace_extension() : fs::path(name);
  for (const char* ext : kImageExtensions) {
    fs::path candidate = dir / stem;
    candidate += ext;
    if (fs::is_regular_file(candidate, ec)) return candidate;
  }
  return {};
}

fs::path FindMask(const fs::path& dir, const std::string& name) {
  std::error_code ec;
  fs::path with_png = dir / name;
  with_png += ".png";
  if (fs::is_regular_file(with_png, ec)) return with_png;
  if (fs::is_regular_file(dir / name, ec)) return dir / name;
  fs::path stem_png = dir / fs::path(name).replace_extension(".png");
  if (fs::is_regular_file(stem_png, ec)) return stem_png;
  return {};
}

std::string SanitizeName(const std::string& name) {
  std::string out = name;
  for (char& c : out)
    if (c == '/' || c == '\\' || c == ' ' || c == ':' || static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '_';
  if (out.empty() || out == "." || out == "..") out = "_" + out;
  return out;
}

CameraIntrinsics IntrinsicsFromK(const Eigen::Matrix3d& K_in, const std::string& where,
                                 double max_skew_ratio) {
  if (!K_in.allFinite()) throw Error(where + ": K is not finite (NaN or Inf)");
  if (!(std::abs(K_in(2, 2)) > 0)) throw Error(where + ": K(3,3) is zero");
  const Eigen::Matrix3d K = K_in / K_in(2, 2);
  const double fx = K(0, 0), fy = K(1, 1);
  if (!(fx > 0) || !(fy > 0))
    throw Error(where + ": K has a non-positive focal length (fx = " + std::to_string(fx) +
                ", fy = " + std::to_string(fy) + ")");
  const double tol = 1e-9 * std::max(fx, fy);
  if (std::abs(K(1, 0)) > tol || std::abs(K(2, 0)) > 1e-9 || std::abs(K(2, 1)) > 1e-9)
    throw Error(where + ": K is not upper triangular");
  if (std::abs(K(0, 1)) > max_skew_ratio * fx)
    throw Error(where + ": K has a skew of " + std::to_string(K(0, 1)) +
                " px, which the pinhole model here does not support");
  CameraIntrinsics c;
  c.fx = fx;
  c.fy = fy;
  c.cx = K(0, 2);
  c.cy = K(1, 2);
  return c;
}

void CameraFromProjection(const Eigen::Matrix<double, 3, 4>& P, const std::string& where,
                          CameraIntrinsics* intrinsics, Rigid3d* cam_from_world, Json* extra) {
  if (!P.allFinite()) throw Error(where + ": projection matrix is not finite (NaN or Inf)");
  Eigen::Matrix3d K;
  try {
    DecomposeProjectionMatrix(P, &K, cam_from_world);
  } catch (const Error& e) {
    throw Error(where + ": " + e.what());
  }
  // Real calibrations (e.g. DTU) carry a tiny skew; a skew below 1e-3 fx moves a pixel at the
  // image border by well under a pixel for any usual field of view, and is recorded.
  *intrinsics = IntrinsicsFromK(K, where, 1e-3);
  const double skew = K(0, 1) / K(2, 2);
  if (extra && skew != 0.0) (*extra)["dropped_skew_px"] = skew;
}

Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& r) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d nearest = svd.matrixU() * svd.matrixV().transpose();
  if (nearest.determinant() < 0) {
    Eigen::Matrix3d u = svd.matrixU();
    u.col(2) *= -1;
    nearest = u * svd.matrixV().transpose();
  }
  return nearest;
}

Json MatrixToJson(const Eigen::MatrixXd& m) {
  Json rows = Json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    Json row = Json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

}  // namespace fvg::import_detail
