#pragma once
// The native dataset folder (docs/import.md, docs/rendering.md): DIR/dataset.json plus images, masks and an
// optional ground-truth mesh. Every reader converts into it; every app reads it.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "fvg/core/camera.h"
#include "fvg/core/json.h"

namespace fvg {

struct DatasetView {
  std::string name;
  std::string image;  // path relative to the dataset root
  std::string mask;   // relative path, empty when the view has no mask
  CameraIntrinsics camera;
  Rigid3d cam_from_world;                     // the given (possibly wrong) pose
  std::optional<Rigid3d> cam_from_world_true; // exact pose, synthetic data only
  Json extra = Json::object();                // any other keys of the view, kept on rewrite

  Camera GivenCamera() const { return {camera, cam_from_world}; }
  // The true camera when known, else the given one.
  Camera TrueCamera() const { return {camera, cam_from_world_true.value_or(cam_from_world)}; }
};

struct Dataset {
  std::filesystem::path root;  // folder holding dataset.json
  std::vector<DatasetView> views;
  std::string ground_truth_mesh;  // relative path, empty when none
  Json extra = Json::object();    // other top-level keys (e.g. "source", "scene"), kept on rewrite

  std::filesystem::path ImagePath(std::size_t i) const { return root / views.at(i).image; }
  std::filesystem::path MaskPath(std::size_t i) const { return root / views.at(i).mask; }
  bool HasMask(std::size_t i) const { return !views.at(i).mask.empty(); }
  bool AllViewsHaveMasks() const;
  std::filesystem::path GroundTruthMeshPath() const {
    return ground_truth_mesh.empty() ? std::filesystem::path() : root / ground_truth_mesh;
  }
  std::vector<Camera> GivenCameras() const;
  std::vector<Camera> TrueCameras() const;
};

// Reads DIR/dataset.json (or the file itself when `path` is a .json file) and validates it:
// format/version, every camera valid, poses finite and rotations unit, unique view names.
// With `check_files`, also that every image and mask exists (sizes are checked by ReadViewMask).
// Throws fvg::Error "<file>: views[i] (name): <what is wrong>".
Dataset ReadDataset(const std::filesystem::path& path, bool check_files = true);

// Serialises to JSON (the layout above).
Json DatasetToJson(const Dataset& dataset);
// Writes root/dataset.json atomically (images and masks are the caller's business).
void WriteDatasetJson(const Dataset& dataset);

// Parses a camera object {"width","height","fx","fy","cx","cy","distortion"}.
CameraIntrinsics IntrinsicsFromJson(const Json& j, const std::string& where);
Json IntrinsicsToJson(const CameraIntrinsics& c);

}  // namespace fvg
