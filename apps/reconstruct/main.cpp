// fvg-reconstruct: reconstruction from a dataset with masks (stages 3, 5 and 6).
//   --method sphere        sphere compression, fast mode (default)
//   --method sphere-paper  sphere compression as in the paper (reference)
//   --method exact-hull | voxel   the exact polyhedral hull / voxel carving (fvg_hull)
// Writes surface.ply (sphere methods: points with normals; surface_mesh.ply beside it, the same
// points meshed on the grid) and summary.json into --out (optionally figures/ like Fig. 4).
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "fvg/app/app.h"
#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/core/progress.h"
#include "fvg/io/dataset.h"
#include "fvg/io/image_io.h"
#include "fvg/recon/dataset_silhouettes.h"
#include "fvg/recon/multi_center.h"
#include "fvg/recon/sphere_compression.h"
#include "fvg/recon/sphere_setup.h"
#include "fvg/recon/surface_io.h"
#ifdef FVG_HAVE_HULL  // the exact-hull / voxel methods (fvg_hull)
#include "fvg/hull/exact_hull.h"
#include "fvg/hull/voxel_carving.h"
#endif

namespace fs = std::filesystem;

namespace {

// Defaults are the libraries' (the options structs'), so every app that shares an option shares
// its default.
struct Args {
  std::string dataset, out, method = fvg::ToString(fvg::SphereCompressionOptions{}.mode);
  int ns = fvg::SphereCompressionOptions{}.ns;
  double tolerance_px = fvg::SphereCompressionOptions{}.tolerance_px;
  int steps = fvg::SphereCompressionOptions{}.steps;
  int max_iterations = fvg::SphereCompressionOptions{}.max_iterations;
  std::string outside_image = fvg::ToString(fvg::VisualHullTestOptions{}.outside_image);
  std::string boundary = "subpixel";
  double margin = fvg::SphereSetupOptions{}.sphere.margin;
  bool true_poses = false;
  bool include_lost = false;
  bool figures = false;
  int figure_view = 1;
  std::string center = fvg::ToString(fvg::SphereSetupOptions{}.center);
  int max_centers = fvg::CoverageOptions{}.max_centers;
  bool no_consistency = false;
  std::string suspects = "keep";
  std::string table_plane = fvg::ToString(fvg::SphereSetupOptions{}.table_plane);
  int threads = 0;  // exact-hull threads (0 = all hardware threads)
#ifdef FVG_HAVE_HULL
  std::string hull_algorithm = fvg::ToString(fvg::ExactHullOptions{}.algorithm);
  int voxel_resolution = fvg::VoxelCarvingOptions{}.resolution;
  double simplify_px = fvg::SilhouettePolygonOptions{}.simplify_px;
#else  // the hull methods are unavailable; the values are shown only
  std::string hull_algorithm = "viewing-edges";
  int voxel_resolution = 128;
  double simplify_px = 0.5;
#endif
};

fvg::SphereSetupOptions SetupOptions(const Args& a) {
  fvg::SphereSetupOptions so;
  so.hull.outside_image = fvg::ParseOutsideImagePolicy(a.outside_image);
  fvg::Require(a.boundary == "subpixel" || a.boundary == "pixel",
               "--boundary: expected subpixel or pixel, got '" + a.boundary + "'");
  so.hull.boundary = a.boundary == "pixel" ? fvg::SilhouetteBoundary::kPixel : fvg::SilhouetteBoundary::kSubpixel;
  so.sphere.margin = a.margin;
  so.use_true_poses = a.true_poses;
  so.center = fvg::ParseCenterChoice(a.center);
  so.table_plane = fvg::ParseTablePlaneChoice(a.table_plane);
  return so;
}

// Masks, centre and sphere of the dataset, with the silhouette consistency check: suspect views
// are named on stderr and in the summary, and dropped or repaired as --suspect-views says.
fvg::SphereSetup PrepareChecked(const Args& a, const fvg::Dataset& dataset, fvg::Json& summary) {
  const fvg::SphereSetupOptions so = SetupOptions(a);
  fvg::SphereSetup setup = fvg::PrepareSphereSetup(dataset, so);
  if (a.no_consistency) {
    summary["consistency"] = nullptr;
    return setup;
  }
  std::vector<std::string> names;
  for (const auto& v : dataset.views) names.push_back(v.name);
  const fvg::SilhouetteConsistency consistency = fvg::CheckSilhouetteConsistency(
      setup.cameras, setup.masks, names, setup.region.center, setup.region.radius, so.hull);
  summary["consistency"] = consistency.ToJson();
  const fvg::SuspectAction action = fvg::ParseSuspectAction(a.suspects);
  for (const std::string& line : fvg::SuspectLines(consistency))
    fvg::LogInfo("warning: " + line + " (--suspect-views " + a.suspects + ")");
  fvg::Json acted = fvg::Json::array();
  if (action != fvg::SuspectAction::kKeep && !consistency.suspects.empty()) {
    std::vector<fvg::Camera> cameras = setup.cameras;
    std::vector<cv::Mat> masks = setup.masks;
    for (std::size_t v : fvg::ApplySuspectAction(consistency, action, &cameras, &masks, &names))
      acted.push_back(dataset.views[v].name);
    fvg::SphereSetupOptions again = so;
    again.known_sphere = fvg::DatasetSphere(dataset);
    setup = fvg::PrepareSphereSetup(std::move(cameras), std::move(masks), names, again);
  }
  summary[action == fvg::SuspectAction::kDrop ? "dropped_views" : "repaired_views"] = acted;
  return setup;
}

void SetupSummary(const fvg::SphereSetup& setup, fvg::Json& summary) {
  summary["center"] = {setup.center.x(), setup.center.y(), setup.center.z()};
  summary["center_method"] = setup.center_method;
  summary["center_message"] = setup.center_message;
  summary["center_inside_distance_m"] = setup.center_inside_distance;
  if (setup.centroid_rays_ok)
    summary["centroid_rays_center"] = {setup.centroid_rays_center.x(), setup.centroid_rays_center.y(),
                                       setup.centroid_rays_center.z()};
  summary["center_rms_ray_distance"] = setup.center_rms_ray_distance;
  summary["radius"] = setup.sphere.radius;
  summary["radius_from_extents"] = setup.sphere.extent_radius;
  summary["radius_grow_steps"] = setup.sphere.grow_steps;
  summary["sphere_source"] = setup.sphere_source;
  summary["sphere_message"] = setup.sphere.message;
  const auto& plane = setup.hull->options().support_plane;
  summary["support_plane"] = plane ? fvg::Json{(*plane)[0], (*plane)[1], (*plane)[2], (*plane)[3]} : fvg::Json(nullptr);
  // The sphere known to hold the hull, when it bounds the hull test (SphereSetup::region).
  summary["bounding_ball"] = setup.region_bounds_hull
                                 ? fvg::Json{{"center", {setup.region.center.x(), setup.region.center.y(), setup.region.center.z()}},
                                             {"radius", setup.region.radius}}
                                 : fvg::Json(nullptr);
  summary["views_used"] = setup.cameras.size();
  summary["clipped_views"] = setup.clipped_views.size();
}

// Fig. 4-like figure: the points of a snapshot projected over one view (yellow moving,
// orange entered, green fixed; lost points are at the centre and not drawn).
cv::Mat DrawSnapshot(const cv::Mat& image, const fvg::Camera& camera, const fvg::SurfaceSnapshot& s) {
  cv::Mat canvas = image.clone();
  if (canvas.channels() == 1) cv::cvtColor(canvas, canvas, cv::COLOR_GRAY2BGR);
  for (std::size_t i = 0; i < s.positions.size(); ++i) {
    if (s.states[i] == fvg::PointState::kLost) continue;
    const auto px = camera.ProjectWorld(s.positions[i]);
    if (!px) continue;
    const cv::Scalar colour = s.states[i] == fvg::PointState::kFixed     ? cv::Scalar(0, 200, 0)
                              : s.states[i] == fvg::PointState::kEntered ? cv::Scalar(0, 140, 255)
                                                                         : cv::Scalar(0, 230, 230);
    cv::circle(canvas, cv::Point(cvRound(px->x()), cvRound(px->y())), 1, colour, cv::FILLED);
  }
  cv::putText(canvas, "iteration " + std::to_string(s.iteration), cv::Point(10, 25), cv::FONT_HERSHEY_SIMPLEX, 0.7,
              cv::Scalar(255, 255, 255), 2);
  return canvas;
}

fvg::SphereCompressionOptions CompressionOptions(const Args& a) {
  fvg::SphereCompressionOptions options;
  options.mode = fvg::ParseCompressionMode(a.method);
  options.ns = a.ns;
  options.tolerance_px = a.tolerance_px;
  options.steps = a.steps;
  options.max_iterations = a.max_iterations;
  return options;
}

void RunSphere(const Args& a, const fvg::Dataset& dataset, fvg::Json& summary) {
  fvg::Stopwatch total;
  const fvg::SphereSetup setup = PrepareChecked(a, dataset, summary);
  for (const auto& name : setup.full_views)
    fvg::LogInfo("warning: view '" + name + "' has a silhouette covering the whole image; it carves nothing");
  fvg::LogInfo("centre " + std::to_string(setup.center.x()) + " " + std::to_string(setup.center.y()) + " " +
               std::to_string(setup.center.z()) + " (" + setup.center_message + "), sphere radius " +
               std::to_string(setup.sphere.radius) + " m (" + setup.sphere.message + ")");

  fvg::CoverageOptions coverage;
  coverage.enabled = a.max_centers > 0;
  coverage.max_centers = std::max(1, a.max_centers);
  fvg::MultiCenterCompression compression(setup.hull, setup.center, setup.sphere.radius, CompressionOptions(a), coverage);
  std::vector<std::shared_ptr<const fvg::SurfaceSnapshot>> snapshots;
  if (a.figures) snapshots.push_back(compression.Snapshot());
  // Progress in centres (at most max_centers; usually far fewer are needed).
  fvg::Progress progress("compressing", static_cast<std::size_t>(coverage.max_centers), true, "centres");
  progress.SetTotalIsBound(true);
  while (compression.Step()) {
    if (a.figures) snapshots.push_back(compression.Snapshot());
    const fvg::MultiCenterSummary& now = compression.Summary();
    progress.Step(std::min(now.centers.size(), static_cast<std::size_t>(coverage.max_centers) - 1),
                  "iteration " + std::to_string(now.iterations));
  }
  const auto final = compression.Snapshot();
  if (a.figures) snapshots.push_back(final);
  const fvg::MultiCenterSummary& s = compression.Summary();
  progress.Done(s.message);
  const double time_ms = setup.time_ms + s.time_ms;

  fvg::WriteSurfacePly(fs::path(a.out) / "surface.ply", *final, a.include_lost);
  const fvg::SurfaceMeshSummary mesh = fvg::WriteSurfaceMeshPly(fs::path(a.out) / "surface_mesh.ply", *final);
  if (a.figures && !snapshots.empty()) {
    const std::size_t view = static_cast<std::size_t>(std::clamp(a.figure_view, 0, static_cast<int>(setup.cameras.size()) - 1));
    const cv::Mat image = fvg::ReadViewImage(dataset, view);
    fvg::EnsureDirectory(fs::path(a.out) / "figures");
    const std::size_t n = snapshots.size();
    fvg::Json files = fvg::Json::array();
    for (std::size_t k : {std::size_t{0}, n / 4, n / 2, (3 * n) / 4, n - 1}) {
      const auto& snap = *snapshots[std::min(k, n - 1)];
      char name[64];
      std::snprintf(name, sizeof name, "figures/fig4_iteration_%03d.png", snap.iteration);
      fvg::WriteImageAtomic(fs::path(a.out) / name, DrawSnapshot(image, setup.cameras[view], snap));
      files.push_back(name);
    }
    summary["figures"] = files;
  }

  const fvg::SphereCompressionSummary& main = compression.MainSummary();
  summary["method"] = a.method == "paper" ? "sphere-paper" : (a.method == "fast" ? "sphere" : a.method);
  summary["time_ms"] = time_ms;
  summary["compression_time_ms"] = s.time_ms;
  summary["main_compression_time_ms"] = main.time_ms;
  summary["coverage_time_ms"] = s.classify_ms;
  summary["setup_time_ms"] = setup.time_ms;
  summary["total_time_ms"] = total.ElapsedMs();
  summary["points_fixed"] = s.points_fixed;
  summary["points_lost"] = s.points_lost;
  summary["lost_fraction"] = s.lost_fraction;
  summary["points_lost_why"] = {{"never_entered_the_hull", s.lost_never_entered},
                                {"hidden_and_seen_by_no_centre", s.lost_hidden}};
  summary["points_unfinished"] = s.points_moving;
  summary["points_total"] = s.points_total;
  summary["main_rays"] = s.main_rays;
  summary["centers"] = s.ToJson()["centers"];
  summary["ns_requested"] = a.ns;
  summary["grid_resolution"] = compression.GridResolution();
  summary["iterations"] = s.iterations;
  summary["projections_tested"] = s.projections_tested;
  summary["termination"] = fvg::ToString(s.termination);
  summary["message"] = s.message;
  summary["tolerance_px"] = a.tolerance_px;
  summary["steps"] = a.steps;
  summary["outside_image"] = a.outside_image;
  summary["boundary"] = a.boundary;
  summary["poses"] = a.true_poses ? "true" : "given";
  summary["views"] = dataset.views.size();
  summary["full_silhouette_views"] = setup.full_views;
  SetupSummary(setup, summary);
  summary["surface_ply"] = "surface.ply";
  summary["surface_ply_contents"] = a.include_lost ? "all points, flagged by 'state'" : "fixed points only";
  summary["surface_mesh_ply"] = "surface_mesh.ply";
  summary["surface_mesh"] = mesh.ToJson();
  if (!mesh.closed)
    fvg::LogInfo("surface mesh: " + std::to_string(mesh.holes) + " holes where " + std::to_string(mesh.points_not_fixed) +
                 " points are not fixed");
  fvg::LogInfo(s.message + " in " + std::to_string(time_ms) + " ms");
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  return fvg::RunApp(
      "fvg-reconstruct",
      "Reconstructs an object from a dataset with masks: sphere compression (sphere, sphere-paper), "
      "exact polyhedral hull (exact-hull) or voxel carving (voxel).",
      argc, argv,
      [&](CLI::App& app) {
        app.add_option("--dataset", a.dataset, "Dataset folder with masks (see fvg-silhouettes)")->required();
        app.add_option("--out", a.out, "Output folder")->required();
        fvg::AddMethodOption(app, a.method, {"exact-hull", "voxel"});
        app.add_option("--ns", a.ns, "Sphere points (cube-sphere grid of 6 N^2 points, N = round(sqrt(ns/6)))")
            ->check(fvg::WithinLimit(6, fvg::limits::kSpherePoints))->capture_default_str();
        app.add_option("--tolerance-px", a.tolerance_px, "Accuracy along each ray, pixel-equivalents")
            ->capture_default_str();
        app.add_option("--steps", a.steps, "sphere-paper: coarse step = distance to the centre / steps")
            ->capture_default_str();
        app.add_option("--max-iterations", a.max_iterations, "Safety stop")->capture_default_str();
        fvg::AddOutsideImageOption(app, a.outside_image);
        app.add_option("--boundary", a.boundary, "Silhouette outline: subpixel (blurred 0.5 level) or pixel")
            ->check(CLI::IsMember({"subpixel", "pixel"}))->capture_default_str();
        app.add_option("--sphere-margin", a.margin, "Bounding-sphere safety margin epsilon (relative)")->capture_default_str();
        app.add_flag("--true-poses", a.true_poses, "Use cam_from_world_true where the dataset has it");
        app.add_flag("--include-lost", a.include_lost, "Also write lost/unfinished points (flagged by 'state')");
        app.add_flag("--figures", a.figures, "Write Fig. 4-like PNGs of intermediate steps into figures/");
        app.add_option("--figure-view", a.figure_view, "View index drawn in the figures")->capture_default_str();
        fvg::AddCenterMethodOption(app, a.center);
        app.add_option("--max-centers", a.max_centers,
                       "Sphere methods: centres at most, for hulls that are not star-shaped around one (0 = plain "
                       "compression from the main centre, no visibility test)")
            ->check(CLI::Range(0, 64))
            ->capture_default_str();
        app.add_flag("--no-consistency", a.no_consistency, "Skip the silhouette consistency check");
        fvg::AddSuspectViewsOption(app, a.suspects);
        fvg::AddTablePlaneOption(app, a.table_plane);
        fvg::AddThreadsOption(app, a.threads, "exact-hull and voxel");
        app.add_option("--exact-hull-algorithm", a.hull_algorithm,
                       "exact-hull: viewing-edges | faces | corefinement (slower references)")
            ->check(CLI::IsMember({"viewing-edges", "faces", "corefinement"}))->capture_default_str();
        app.add_option("--voxel-resolution", a.voxel_resolution, "voxel: grid points along the box's longest side")
            ->check(CLI::Range(4, 1024))->capture_default_str();
        app.add_option("--simplify-px", a.simplify_px, "exact-hull: polygon simplification tolerance (px; 0 = none)")
            ->check(CLI::NonNegativeNumber)->capture_default_str();
      },
      [&] {
        fvg::ParseOptionValues([&] {  // bad values are command-line errors (exit 2), found before any work
          const bool sphere = a.method == "sphere" || a.method == "sphere-paper" || a.method == "fast" || a.method == "paper";
          fvg::Require(sphere || a.method == "exact-hull" || a.method == "voxel",
                       "--method: unknown method '" + a.method + "' (expected sphere, sphere-paper, exact-hull or voxel)");
          fvg::ParseOutsideImagePolicy(a.outside_image);
          fvg::ParseExactHullAlgorithm(a.hull_algorithm);
          fvg::Require(a.boundary == "subpixel" || a.boundary == "pixel",
                       "--boundary: expected subpixel or pixel, got '" + a.boundary + "'");
          if (sphere) {
            std::string why;
            fvg::Require(CompressionOptions(a).Check(&why), "sphere compression options: ", why);  // the library's words
          }
        });
        const fvg::Dataset dataset = fvg::ReadDataset(a.dataset);
        a.out = fvg::OpenOutputFolder(a.out).string();  // written there; --out changes only on success
        fvg::Json summary;
        summary["dataset"] = fs::absolute(dataset.root).string();
        if (a.method == "sphere" || a.method == "sphere-paper" || a.method == "fast" || a.method == "paper") {
          RunSphere(a, dataset, summary);
        }
        // exact-hull and voxel: fvg_hull writes fs::path(a.out) / "surface.ply" and fills `summary`
        // (at least "method" and "time_ms"); FVG_HAVE_HULL is defined when fvg_hull is linked.
        else if (a.method == "exact-hull" || a.method == "voxel") {
#ifdef FVG_HAVE_HULL
          // Same masks, cameras and verified bounding sphere as the sphere methods; the hull is
          // cut by the cube around that sphere. Empty or non-closed results fail with the reason.
          const fvg::SphereSetupOptions so = SetupOptions(a);
          const fvg::Stopwatch watch;
          const fvg::SphereSetup setup = PrepareChecked(a, dataset, summary);
          fvg::AxisBox box = fvg::AxisBox::AroundSphere(setup.region.center, setup.region.radius);
          box.min = fvg::RaiseToSupportPlane(box.min, setup.hull->options().support_plane);
          const double setup_ms = watch.ElapsedMs();
          fvg::TriangleMesh mesh;
          if (a.method == "exact-hull") {
            fvg::SilhouettePolygonOptions po;
            po.outside_image = so.hull.outside_image;
            po.simplify_px = a.simplify_px;
            std::vector<fvg::ViewPolygons> views;
            for (std::size_t i = 0; i < setup.cameras.size(); ++i)
              views.push_back(fvg::PolygonsFromMask(setup.cameras[i], setup.masks[i], po));
            fvg::ExactHullSummary hs;
            fvg::ExactHullOptions ho;
            ho.num_threads = a.threads;
            ho.algorithm = fvg::ParseExactHullAlgorithm(a.hull_algorithm);
            mesh = fvg::ComputeExactVisualHull(views, box, ho, &hs);
            summary["threads"] = a.threads;
            summary["algorithm"] = fvg::ToString(hs.algorithm);
            summary["status"] = fvg::ToString(hs.status);
            fvg::Require(hs.Ok(), "exact hull of " + a.dataset + ": " + fvg::ToString(hs.status) + ": " + hs.message);
            summary["volume"] = hs.volume;
            summary["area"] = hs.area;
            summary["polygon_edges"] = hs.polygon_edges;
            summary["hull_time_ms"] = hs.time_ms;
            summary["closed"] = true;
            summary["message"] = hs.message;
          } else {
            fvg::VoxelCarvingSummary vs;
            fvg::VoxelCarvingOptions vo;
            vo.resolution = a.voxel_resolution;
            vo.num_threads = a.threads;
            mesh = fvg::CarveVoxels(*setup.hull, box, vo, &vs);
            summary["threads"] = a.threads;
            summary["voxel_resolution"] = a.voxel_resolution;
            fvg::Require(!mesh.empty(), "voxel carving of " + a.dataset + ": " + vs.message);
            summary["volume"] = vs.mesh_volume;
            summary["voxel_size"] = vs.voxel_size;
            summary["closed"] = vs.closed;
            summary["message"] = vs.message;
          }
          fvg::WriteMesh(fs::path(a.out) / "surface.ply", mesh);
          summary["method"] = a.method;
          summary["time_ms"] = watch.ElapsedMs();
          summary["setup_time_ms"] = setup_ms;
          summary["vertices"] = mesh.vertices.size();
          summary["faces"] = mesh.faces.size();
          summary["views"] = dataset.views.size();
          SetupSummary(setup, summary);
          summary["outside_image"] = a.outside_image;
          summary["surface_ply"] = "surface.ply";
          fvg::LogInfo(a.method + ": " + std::to_string(mesh.faces.size()) + " triangles in " +
                       std::to_string(watch.ElapsedMs()) + " ms");
#else
          throw fvg::Error("--method " + a.method + ": not available in this build (fvg_hull)");
#endif
        }
        else {
          throw fvg::Error("--method: unknown method '" + a.method + "' (expected sphere, sphere-paper, exact-hull or voxel)");
        }
        fvg::WriteSummary(a.out, "fvg-reconstruct", summary);
      });
}
