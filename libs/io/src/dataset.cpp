#include "fvg/io/dataset.h"

#include <set>

#include "fvg/core/error.h"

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
}  // namespace

Dataset ReadDataset(const fs::path& path, bool check_files) {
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
  if (j.value("format", "") != "fvg-dataset")
    throw Error(where + ": \"format\" must be \"fvg-dataset\"");
  if (!j.contains("version") || !j["version"].is_number_integer() || j["version"].get<int>() != 1)
    throw Error(where + ": unsupported \"version\" (this build reads version 1)");
  if (j.contains("units") && j["units"] != "m") throw Error(where + ": \"units\" must be \"m\"");

  Dataset ds;
  ds.root = file.parent_path().empty() ? fs::path(".") : file.parent_path();
  const Json& views = RequireKey(j, "views", where);
  if (!views.is_array() || views.empty()) throw Error(where + ": \"views\" must be a non-empty array");
  std::set<std::string> names;
  for (std::size_t i = 0; i < views.size(); ++i) {
    const Json& jv = views[i];
    std::string here = where + ": views[" + std::to_string(i) + "]";
    DatasetView v;
    v.name = RequireString(jv, "name", here);
    here += " (" + v.name + ")";
    if (!names.insert(v.name).second) throw Error(here + ": duplicate view name");
    v.image = RequireString(jv, "image", here);
    if (jv.contains("mask") && !jv["mask"].is_null()) v.mask = RequireString(jv, "mask", here);
    v.camera = IntrinsicsFromJson(RequireKey(jv, "camera", here), here + ": camera");
    v.cam_from_world = RequirePose(jv, "cam_from_world", here);
    if (jv.contains("cam_from_world_true")) v.cam_from_world_true = RequirePose(jv, "cam_from_world_true", here);
    for (auto it = jv.begin(); it != jv.end(); ++it)
      if (!kViewKeys.count(it.key())) v.extra[it.key()] = it.value();
    if (check_files) {
      if (!fs::exists(ds.root / v.image)) throw Error(here + ": image not found: " + (ds.root / v.image).string());
      if (!v.mask.empty() && !fs::exists(ds.root / v.mask))
        throw Error(here + ": mask not found: " + (ds.root / v.mask).string());
    }
    ds.views.push_back(std::move(v));
  }
  if (j.contains("ground_truth") && j["ground_truth"].is_object() && j["ground_truth"].contains("mesh")) {
    ds.ground_truth_mesh = RequireString(j["ground_truth"], "mesh", where + ": ground_truth");
    if (check_files && !fs::exists(ds.root / ds.ground_truth_mesh))
      throw Error(where + ": ground_truth mesh not found: " + (ds.root / ds.ground_truth_mesh).string());
  }
  for (auto it = j.begin(); it != j.end(); ++it)
    if (!kTopKeys.count(it.key())) ds.extra[it.key()] = it.value();
  return ds;
}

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
  for (const auto& v : ds.views) {
    std::string why;
    if (!v.camera.IsValid(&why) || !v.cam_from_world.IsValid(&why))
      throw Error((ds.root / "dataset.json").string() + ": view " + v.name + ": " + why);
  }
  WriteJsonFile(ds.root / "dataset.json", DatasetToJson(ds));
}

}  // namespace fvg
