#include "fvg/sim/render_dataset.h"

#include <cmath>
#include <numbers>
#include <cstdio>
#include <opencv2/core.hpp>
#include <random>

#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/core/progress.h"
#include "fvg/io/image_io.h"
#include "fvg/io/mesh_io.h"
#include "fvg/sim/objects.h"

namespace fvg {
namespace {

std::string ViewName(std::size_t i) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "view_%03zu", i);
  return buffer;
}

// Per-view seeds derived from the dataset seed (independent streams for noise and masks).
std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t stream, std::uint64_t index) {
  std::uint64_t h = seed * 0x9E3779B97F4A7C15ull + stream * 0xBF58476D1CE4E5B9ull + index;
  h ^= h >> 31;
  h *= 0x94D049BB133111EBull;
  h ^= h >> 29;
  return h;
}
}  // namespace

CameraIntrinsics DefaultIntrinsics(int width, int height, double focal) {
  CameraIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = k.fy = focal;
  k.cx = (width - 1) / 2.0;
  k.cy = (height - 1) / 2.0;
  k.distortion = {0, 0, 0, 0, 0};
  return k;
}

bool RenderDatasetOptions::Check(std::string* why) const {
  std::string w;
  if (!intrinsics.IsValid(&w)) {
    if (why) *why = "camera: " + w;
    return false;
  }
  if (!render.Check(&w) || !pose_error.Check(&w) || !silhouette_error.Check(&w)) {
    if (why) *why = w;
    return false;
  }
  return true;
}

RenderDatasetSummary RenderDataset(const Renderer& renderer, const std::vector<Station>& stations,
                                   const RenderDatasetOptions& options,
                                   const std::filesystem::path& out_dir) {
  std::string why;
  if (!options.Check(&why)) throw Error("render dataset options: " + why);
  Require(!stations.empty(), "render dataset: no camera stations");
  Stopwatch total;
  EnsureDirectory(out_dir / "images");
  EnsureDirectory(out_dir / "masks");
  const bool corrupt_masks = options.silhouette_error.Any();
  if (corrupt_masks) EnsureDirectory(out_dir / "masks_true");
  if (options.write_depth) EnsureDirectory(out_dir / "depth");

  RenderDatasetSummary summary;
  Dataset& dataset = summary.dataset;
  dataset.root = out_dir;
  std::mt19937_64 pose_rng(DeriveSeed(options.seed, 1, 0));
  const Rigid3d hand_eye = DrawHandEyeOffset(options.pose_error, &pose_rng);

  Progress progress("rendering", stations.size(), options.progress, "views");
  for (std::size_t i = 0; i < stations.size(); ++i) {
    const Station& station = stations[i];
    DatasetView view;
    view.name = ViewName(i);
    view.image = "images/" + view.name + ".png";
    view.mask = "masks/" + view.name + ".png";
    view.camera = options.intrinsics;
    view.cam_from_world_true = station.cam_from_world;
    view.cam_from_world = PerturbPose(station.cam_from_world, options.pose_error, hand_eye, &pose_rng);

    RenderOptions render = options.render;
    render.noise_seed = DeriveSeed(options.seed, 2, i);
    render.with_depth = options.write_depth;
    const RenderedView rendered = renderer.RenderView({options.intrinsics, station.cam_from_world}, render);
    summary.rays_cast += rendered.rays_cast;
    summary.render_ms += rendered.time_ms;

    WriteImageAtomic(out_dir / view.image, rendered.image);
    if (corrupt_masks) {
      WriteImageAtomic(out_dir / "masks_true" / (view.name + ".png"), rendered.mask);
      WriteImageAtomic(out_dir / view.mask,
                       ApplySilhouetteErrors(rendered.mask, options.silhouette_error, DeriveSeed(options.seed, 3, i)));
      view.extra["mask_true"] = "masks_true/" + view.name + ".png";
    } else {
      WriteImageAtomic(out_dir / view.mask, rendered.mask);
    }
    if (options.write_depth) {
      cv::Mat depth16;
      rendered.depth.convertTo(depth16, CV_16UC1, 1e4);  // 0.1 mm units, saturating at 6.5 m
      WriteImageAtomic(out_dir / "depth" / (view.name + ".png"), depth16);
      view.extra["depth"] = "depth/" + view.name + ".png";
    }
    const Rigid3d& given = view.cam_from_world;
    const Rigid3d& truth = *view.cam_from_world_true;
    view.extra["station"] = Json{{"name", station.name}, {"ring", station.ring}, {"index", station.index}};
    view.extra["pose_error"] =
        Json{{"rotation_deg", RotationAngle(given.rotation, truth.rotation) * 180.0 / std::numbers::pi},
             {"translation_m", (given.Inverse().translation - truth.Inverse().translation).norm()}};
    view.extra["object_pixels"] = rendered.object_pixels;
    dataset.views.push_back(std::move(view));
    progress.Step(i + 1, dataset.views.back().name + " (" + station.name + ")");
  }
  progress.Done();

  WriteMesh(out_dir / "object.ply", renderer.scene().object);
  dataset.ground_truth_mesh = "object.ply";
  dataset.extra["source"] = "fvg-render";
  Json scene = options.scene_description;
  const Scene& s = renderer.scene();
  scene["texture"] = TextureKindName(s.texture.kind);
  scene["table"] = Json{{"plane_z", 0.0}, {"half_extent", s.table_half_extent}, {"visible", s.show_table}};
  scene["seed"] = options.seed;
  scene["noise_sigma"] = options.render.noise_sigma;
  scene["pose_error"] = Json{{"rotation_deg", options.pose_error.rotation_deg},
                             {"translation_m", options.pose_error.translation_m},
                             {"hand_eye_rotation_deg", options.pose_error.hand_eye_rotation_deg},
                             {"hand_eye_translation_m", options.pose_error.hand_eye_translation_m}};
  scene["hand_eye_offset"] = ToJson(hand_eye);
  scene["silhouette_error"] = Json{{"grow_px", options.silhouette_error.grow_px},
                                   {"boundary_flip_probability", options.silhouette_error.boundary_flip_probability},
                                   {"spurious_blobs", options.silhouette_error.spurious_blobs}};
  dataset.extra["scene"] = scene;
  // dataset.json last: a folder without it is visibly incomplete.
  WriteDatasetJson(dataset);

  summary.views = dataset.views.size();
  summary.total_ms = total.ElapsedMs();
  summary.rays_per_second = summary.render_ms > 0 ? summary.rays_cast / (summary.render_ms / 1e3) : 0.0;
  return summary;
}

RenderDatasetSummary RenderObjectDataset(const std::string& object_name_or_mesh_path,
                                         const ObjectOptions& object_options, const Scene& appearance,
                                         const StationOptions& station_options,
                                         const std::optional<Eigen::Vector3d>& center,
                                         RenderDatasetOptions options,
                                         const std::filesystem::path& out_dir) {
  Scene scene = appearance;
  scene.object = MakeObject(object_name_or_mesh_path, object_options);
  const Eigen::Vector3d target =
      center.value_or(Eigen::Vector3d(0.5 * (scene.object.BoundingMin() + scene.object.BoundingMax())));
  const std::vector<Station> stations = PaperStations(station_options, target);
  const Renderer renderer(std::move(scene));
  Json& d = options.scene_description;
  d["object"] = object_name_or_mesh_path;
  d["triangles"] = renderer.scene().object.faces.size();
  d["center"] = fvg::ToJson(target);
  d["resolution"] = object_options.resolution;
  d["scale"] = object_options.scale;
  d["yaw_deg"] = object_options.yaw_deg;
  d["offset_xy"] = {object_options.offset_xy.x(), object_options.offset_xy.y()};
  auto radius = [&](double r, double alpha_deg) {
    return r > 0 ? r : station_options.distance * std::sin(alpha_deg * std::numbers::pi / 180.0);
  };
  d["stations"] = Json{{"layout", "paper"},
                       {"top", station_options.include_top},
                       {"top_distance", station_options.top_distance},
                       {"n1", station_options.n1},
                       {"alpha1_deg", station_options.alpha1_deg},
                       {"r1", radius(station_options.r1, station_options.alpha1_deg)},
                       {"n2", station_options.n2},
                       {"alpha2_deg", station_options.alpha2_deg},
                       {"r2", radius(station_options.r2, station_options.alpha2_deg)}};
  return RenderDataset(renderer, stations, options, out_dir);
}

}  // namespace fvg
