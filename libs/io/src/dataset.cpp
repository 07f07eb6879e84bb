#include "fvg/io/dataset.h"

#include <cmath>
#include <set>

#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/core/limits.h"

namespace fvg {
namespace fs = std::filesystem;

bool Dataset::AllViewsHaveMasks() const {
  for (const auto& v : views)
    if (v.mask.empty()) return false;
  return !views.empty();
}

std::vector<Camera> Dataset::GivenCameras() const {
  std::vector<Camera> cams;
  for (const auto& v : views) cams.push_back(v.GivenCamera());
  return cams;
}

std::vector<Camera> Dataset::TrueCameras() const {
  std::vector<Camera> cams;
  for (const auto& v : views) cams.push_back(v.TrueCamera());
  return cams;
}

CameraIntrinsics IntrinsicsFromJson(const Json& j, const std::string& where) {
  CameraIntrinsics c;
  const double w = RequireNumber(j, "width", where), h = RequireNumber(j, "height", where);
  if (w != std::floor(w) || h != std::floor(h)) throw Error(where + ": width and height must be integers");
  if (!(w >= 1 && h >= 1 && w <= kMaxImageSide && h <= kMaxImageSide))
    throw Error(where + ": width and height must lie in 1.." + std::to_string(kMaxImageSide));
  c.width = static_cast<int>(w);
  c.height = static_cast<int>(h);
  c.fx = RequireNumber(j, "fx", where);
  c.fy = RequireNumber(j, "fy", where);
  c.cx = RequireNumber(j, "cx", where);
  c.cy = RequireNumber(j, "cy", where);
  if (j.contains("distortion")) {
    const Json& d = j["distortion"];
    if (!d.is_array()) throw Error(where + ": \"distortion\" must be an array");
    for (const auto& x : d) {
      if (!x.is_number()) throw Error(where + ": \"distortion\" holds a non-number (NaN is written as null)");
      c.distortion.push_back(x.get<double>());
    }
  }
  std::string why;
  if (!c.IsValid(&why)) throw Error(where + ": " + why);
  return c;
}

Json IntrinsicsToJson(const CameraIntrinsics& c) {
  Json j = {{"width", c.width}, {"height", c.height}, {"fx", c.fx}, {"fy", c.fy}, {"cx", c.cx}, {"cy", c.cy}};
  j["distortion"] = c.distortion.empty() ? Json::array({0, 0, 0, 0, 0}) : Json(c.distortion);
  return j;
}

namespace {
const std::set<std::string> kViewKeys = {"name", "image", "mask", "camera", "cam_from_world",
                                         "cam_from_world_true"};
const std::set<std::string> kTopKeys = {"format", "version", "units", "views", "ground_truth"};

std::string RequireString(const Json& j, const std::string& key, const std::string& where) {
  const Json& v = RequireKey(j, key, where);
  if (!v.is_string() || v.get<std::string>().empty())
    throw Error(where + ": \"" + key + "\" must be a non-empty string");
  return v.get<std::string>();
}

// A file the dataset references: relative, inside the dataset folder.
std::string RequireConfinedPath(const Json& j, const std::string& key, const std::string& where) {
  const std::string path = RequireString(j, key, where);
  std::string why;
  if (!IsConfinedRelativePath(path, &why))
    throw Error(where + ": \"" + key + "\" path '" + path + "' " + why +
                "; a dataset references only files inside its folder (link or copy the file in)");
  return path;
}

void RequireDatasetFile(const fs::path& path, const std::string& where, const std::string& what) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(where + ": " + what + " not found: " + path.string());
  try {
    RequireRegularFile(path);
  } catch (const Error& e) {
    throw Error(where + ": " + what + " " + e.what());
  }
}
}  // namespace

namespace {
Dataset ReadDatasetUnchecked(const fs::path& path, bool check_files);
}

Dataset ReadDataset(const fs::path& path, bool check_files) {
  return NameFailures(path.string(), [&] { return ReadDatasetUnchecked(path, check_files); });
}

namespace {
Dataset ReadDatasetUnchecked(const fs::path& path, bool check_files) {
  fs::path file = path;
  std::error_code ec;
  if (fs::is_directory(path, ec)) file = path / "dataset.json";
  if (!fs::exists(file, ec)) {
    if (!fs::exists(path, ec)) throw Error(path.string() + ": dataset folder not found");
    throw Error(file.string() + ": not found (a dataset folder holds dataset.json)");
  }
  const Json j = ReadJsonFile(file);
  const std::string where = file.string();
  if (!j.is_object()) throw Error(where + ": expected a JSON object");
  if (!j.contains("format") || !j["format"].is_string() || j["format"] != "fvg-dataset")
    throw Error(where + ": \"format\" must be \"fvg-dataset\"");
  if (!j.contains("version") || !j["version"].is_number_integer() || j["version"].get<int>() != 1)
    throw Error(where + ": unsupported \"version\" (this build reads version 1)");
  if (j.contains("units") && (!j["units"].is_string() || j["units"] != "m")) throw Error(where + ": \"units\" must be \"m\"");

  Dataset ds;
  ds.root = file.parent_path().empty() ? fs::path(".") : file.parent_path();
  const Json& views = RequireKey(j, "views", where);
  if (!views.is_array() || views.empty()) throw Error(where + ": \"views\" must be a non-empty array");
  if (!limits::kViews.Allows(static_cast<double>(views.size())))
    throw Error(where + ": " + limits::kViews.Message(static_cast<double>(views.size())));
  std::set<std::string> names;
  for (std::size_t i = 0; i < views.size(); ++i) {
    const Json& jv = views[i];
    std::string here = where + ": views[" + std::to_string(i) + "]";
    DatasetView v;
    v.name = RequireString(jv, "name", here);
    std::string why;
    // Apps name output files after views (masks/<name>.png): a name is one plain file name.
    if (!IsPlainFileName(v.name, &why))
      throw Error(here + ": view name '" + v.name + "' " + why + " (view names become file names)");
    here += " (" + v.name + ")";
    if (!names.insert(v.name).second) throw Error(here + ": duplicate view name");
    v.image = RequireConfinedPath(jv, "image", here);
    if (jv.contains("mask") && !jv["mask"].is_null()) v.mask = RequireConfinedPath(jv, "mask", here);
    v.camera = IntrinsicsFromJson(RequireKey(jv, "camera", here), here + ": camera");
    v.cam_from_world = RequirePose(jv, "cam_from_world", here);
    if (jv.contains("cam_from_world_true")) v.cam_from_world_true = RequirePose(jv, "cam_from_world_true", here);
    for (auto it = jv.begin(); it != jv.end(); ++it)
      if (!kViewKeys.count(it.key())) v.extra[it.key()] = it.value();
    if (check_files) {
      RequireDatasetFile(ds.root / v.image, here, "image");
      if (!v.mask.empty()) RequireDatasetFile(ds.root / v.mask, here, "mask");
    }
    ds.views.push_back(std::move(v));
  }
  if (j.contains("ground_truth") && j["ground_truth"].is_object() && j["ground_truth"].contains("mesh")) {
    ds.ground_truth_mesh = RequireConfinedPath(j["ground_truth"], "mesh", where + ": ground_truth");
    if (check_files) RequireDatasetFile(ds.root / ds.ground_truth_mesh, where + ": ground_truth", "mesh");
  }
  for (auto it = j.begin(); it != j.end(); ++it)
    if (!kTopKeys.count(it.key())) ds.extra[it.key()] = it.value();
  return ds;
}
}  // namespace

Json DatasetToJson(const Dataset& ds) {
  Json j = {{"format", "fvg-dataset"}, {"version", 1}, {"units", "m"}};
  Json views = Json::array();
  for (const auto& v : ds.views) {
    Json jv = v.extra.is_object() ? v.extra : Json::object();
    jv["name"] = v.name;
    jv["image"] = v.image;
    if (!v.mask.empty()) jv["mask"] = v.mask;
    jv["camera"] = IntrinsicsToJson(v.camera);
    jv["cam_from_world"] = ToJson(v.cam_from_world);
    if (v.cam_from_world_true) jv["cam_from_world_true"] = ToJson(*v.cam_from_world_true);
    views.push_back(std::move(jv));
  }
  j["views"] = std::move(views);
  if (!ds.ground_truth_mesh.empty()) j["ground_truth"] = {{"mesh", ds.ground_truth_mesh}};
  if (ds.extra.is_object())
    for (auto it = ds.extra.begin(); it != ds.extra.end(); ++it) j[it.key()] = it.value();
  return j;
}

void WriteDatasetJson(const Dataset& ds) {
  Require(!ds.root.empty(), "WriteDatasetJson: dataset root folder not set");
  const std::string where = (ds.root / "dataset.json").string();
  for (const auto& v : ds.views) {
    std::string why;
    if (!v.camera.IsValid(&why) || !v.cam_from_world.IsValid(&why)) throw Error(where + ": view " + v.name + ": " + why);
    if (!IsPlainFileName(v.name, &why)) throw Error(where + ": view name '" + v.name + "' " + why);
    for (const std::string* file : {&v.image, &v.mask})
      if (!file->empty() && !IsConfinedRelativePath(*file, &why))
        throw Error(where + ": view " + v.name + ": path '" + *file + "' " + why);
  }
  std::string why;
  if (!ds.ground_truth_mesh.empty() && !IsConfinedRelativePath(ds.ground_truth_mesh, &why))
    throw Error(where + ": ground_truth mesh path '" + ds.ground_truth_mesh + "' " + why);
  WriteJsonFile(ds.root / "dataset.json", DatasetToJson(ds));
}

}  // namespace fvg
