#pragma once
// Internal: what each format reader produces (phase 1), and the text helpers they share.
#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "fvg/core/camera.h"
#include "fvg/core/json.h"
#include "fvg/import/import.h"

namespace fvg::import_detail {

enum class MaskSource { kNone, kFile, kAlpha };

struct PlannedView {
  std::string name;                 // unique; also the output file stem
  std::string origin;               // "file:line" (or "file: key") the view came from, for messages
  std::filesystem::path image;      // source image (exists)
  MaskSource mask_source = MaskSource::kNone;
  std::filesystem::path mask;       // source mask file for kFile (exists)
  // Intrinsics for the image as found on disk (width x height); throws fvg::Error (naming
  // `origin`) when the image size does not fit the calibration.
  std::function<CameraIntrinsics(int width, int height)> make_camera;
  Rigid3d cam_from_world;
  // A mask of this size is accepted besides the image size and resized to the image (DTU: the
  // masks are at the calibration resolution, the images at half of it). 0 = image size only.
  int mask_calibration_width = 0, mask_calibration_height = 0;
  Json extra = Json::object();      // stored in the view's extra keys
};

struct ImportPlan {
  std::vector<PlannedView> views;
  Json source = Json::object();  // dataset extra "source"
};

ImportPlan PlanMiddlebury(const ImportOptions& options);
ImportPlan PlanDtuNpz(const ImportOptions& options);
ImportPlan PlanNerf(const ImportOptions& options);
ImportPlan PlanColmap(const ImportOptions& options);
ImportPlan PlanPMatrices(const ImportOptions& options);

// ---- shared helpers (text.cpp) ----
struct TextLine {
  int number = 0;     // 1-based
  std::string text;   // without the newline and trailing '\r'
};
// Every line of a text file, numbered; throws fvg::Error naming the file when unreadable.
std::vector<TextLine> ReadTextLines(const std::filesystem::path& path);
// Blank or starting with '#' (after leading white space).
bool IsBlankOrComment(std::string_view line);
std::vector<std::string_view> SplitWhitespace(std::string_view line);
std::string Where(const std::filesystem::path& file, int line);
// Strict parsing of a whole token; `where` prefixes the message ("file:12").
double ParseFiniteDouble(std::string_view token, const std::string& where, const std::string& what);
long ParseInteger(std::string_view token, const std::string& where, const std::string& what);

// Image files: extensions OpenCV reads that we look for when a name has none.
bool HasImageExtension(const std::filesystem::path& path);
// `name` itself when it is an existing file in `dir`, else dir/stem(name).{png,jpg,...}; empty
// path when nothing exists.
std::filesystem::path FindImage(const std::filesystem::path& dir, const std::string& name);
// COLMAP convention for a mask of image NAME: MASKDIR/NAME.png, else MASKDIR/NAME, else
// MASKDIR/stem(NAME).png; empty path when none exists.
std::filesystem::path FindMask(const std::filesystem::path& dir, const std::string& name);
// Throws fvg::Error "<where>: <what> '<name>' ..." unless `name` is a relative path that stays
// inside `folder` (no "..", not absolute): a file a camera file references lies in its folder.
void RequireInside(const std::string& name, const std::filesystem::path& folder, const std::string& where,
                   const std::string& what);
// A name usable as a file stem: path separators, spaces and control characters replaced by '_',
// "." and ".." prefixed with '_'.
std::string SanitizeName(const std::string& name);

// Intrinsics from an upper-triangular K (normalised so K(2,2) = 1); throws when K has a skew
// larger than `max_skew_ratio` * fx or is not upper triangular with positive focal lengths.
CameraIntrinsics IntrinsicsFromK(const Eigen::Matrix3d& K, const std::string& where,
                                 double max_skew_ratio);
// K, R, t from P with the checks above; records the dropped skew (if any) in `extra`.
void CameraFromProjection(const Eigen::Matrix<double, 3, 4>& P, const std::string& where,
                          CameraIntrinsics* intrinsics, Rigid3d* cam_from_world, Json* extra);

// Nearest proper rotation (SVD) to a matrix that passed IsRotationMatrix with a loose tolerance
// (text files store rotations to 6-8 digits: Middlebury's are orthonormal to ~1.4e-6 only).
Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& r);
// Loose tolerance for rotations read from files (max |R^T R - I|).
inline constexpr double kFileRotationTolerance = 1e-5;

Json MatrixToJson(const Eigen::MatrixXd& m);
std::string PathString(const std::filesystem::path& p);

}  // namespace fvg::import_detail
