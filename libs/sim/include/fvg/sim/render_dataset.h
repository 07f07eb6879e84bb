#pragma once
// Renders a whole synthetic dataset folder (docs/rendering.md): images/, masks/, object.ply
// (ground truth), dataset.json with given and true poses. Deterministic given the seed.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "fvg/core/camera.h"
#include "fvg/core/json.h"
#include "fvg/io/dataset.h"
#include "fvg/sim/noise.h"
#include "fvg/sim/objects.h"
#include "fvg/sim/renderer.h"
#include "fvg/sim/stations.h"

namespace fvg {

// 640x480 with fx = fy = `focal`, principal point at the image centre ((w-1)/2, (h-1)/2).
CameraIntrinsics DefaultIntrinsics(int width = 640, int height = 480, double focal = 800.0);

struct RenderDatasetOptions {
  CameraIntrinsics intrinsics = DefaultIntrinsics();
  RenderOptions render;                 // noise_seed is derived per view from `seed`
  PoseErrorOptions pose_error;
  SilhouetteErrorOptions silhouette_error;  // when Any(): exact masks go to masks_true/
  std::uint64_t seed = 1;
  bool write_depth = false;             // depth/view_XXX.png, 16-bit, units of 0.1 mm
  bool progress = true;                 // fvg::Progress lines per view
  Json scene_description = Json::object();  // stored as dataset.json "scene" (e.g. object name)

  bool Check(std::string* why = nullptr) const;
};

struct RenderDatasetSummary {
  Dataset dataset;            // as written (root = output folder)
  std::size_t views = 0;
  std::size_t rays_cast = 0;
  double render_ms = 0.0;     // ray casting only
  double total_ms = 0.0;      // including encoding and writing
  double rays_per_second = 0.0;  // rays_cast / render time
  Json ToJson() const;        // views, rays_cast, rays_per_second, render_ms, total_ms
};

// Renders every station and writes the dataset into `out_dir` (created if needed). The
// renderer must have been built for the scene to save as ground truth.
RenderDatasetSummary RenderDataset(const Renderer& renderer, const std::vector<Station>& stations,
                                   const RenderDatasetOptions& options,
                                   const std::filesystem::path& out_dir);

// Everything fvg-render does, for other stages (e.g. fvg-run --object): makes the object
// (MakeObject), puts it into `appearance` (its object mesh is replaced), renders the paper's
// stations around `center` (default: the centre of the object's bounding box) and writes the
// dataset. `scene_description` gets the object, triangle count, centre and station options.
RenderDatasetSummary RenderObjectDataset(const std::string& object_name_or_mesh_path,
                                         const ObjectOptions& object_options, const Scene& appearance,
                                         const StationOptions& stations,
                                         const std::optional<Eigen::Vector3d>& center,
                                         RenderDatasetOptions options,
                                         const std::filesystem::path& out_dir);

}  // namespace fvg
