// fvg-reconstruct: reconstruction from a dataset with masks (stages 3, 5 and 6) by any registered
// method (fvg/methods/reconstructor.h: sphere, sphere-paper, exact-hull, voxel).
// Writes surface.ply (point methods: points with normals, and for the sphere methods
// surface_mesh.ply beside it, the same points meshed on the grid; mesh methods: the mesh) and
// summary.json into --out (optionally figures/ like Fig. 4, for the step-by-step methods).
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "fvg/app/app.h"
#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/core/progress.h"
#include "fvg/io/dataset.h"
#include "fvg/io/image_io.h"
#include "fvg/io/mesh_io.h"
#include "fvg/methods/method_flags.h"
#include "fvg/recon/dataset_silhouettes.h"
#include "fvg/recon/multi_center.h"
#include "fvg/recon/sphere_setup.h"
#include "fvg/recon/surface_io.h"

namespace fs = std::filesystem;

namespace {

// The command line. The setup's defaults are the options structs' (so every app that shares an
// option shares its default); the methods' options are theirs (fvg::MethodFlags).
struct Args {
  std::string dataset, out, method = fvg::kDefaultReconstructor;
  fvg::MethodFlags method_flags;
  std::string outside_image = fvg::ToString(fvg::VisualHullTestOptions{}.outside_image);
  std::string boundary = fvg::ToString(fvg::VisualHullTestOptions{}.boundary);
  double margin = fvg::SphereSetupOptions{}.sphere.margin;
  bool true_poses = false;
  bool include_lost = false;
  bool figures = false;
  int figure_view = 1;
  std::string center = fvg::ToString(fvg::SphereSetupOptions{}.center);
  bool no_consistency = false;
  std::string suspects = fvg::ToString(fvg::DatasetSilhouetteOptions{}.suspects);
  std::string table_plane = fvg::ToString(fvg::SphereSetupOptions{}.table_plane);
};

fvg::SphereSetupOptions SetupOptions(const Args& a) {
  fvg::SphereSetupOptions so;
  so.hull.outside_image = fvg::ParseOutsideImagePolicy(a.outside_image);
  so.hull.boundary = fvg::ParseSilhouetteBoundary(a.boundary);
  so.sphere.margin = a.margin;
  so.use_true_poses = a.true_poses;
  so.center = fvg::ParseCenterChoice(a.center);
  so.table_plane = fvg::ParseTablePlaneChoice(a.table_plane);
  return so;
}

// Masks, centre and sphere of the dataset, with the silhouette consistency check: suspect views
// are named on stderr and in the summary, and dropped or repaired as --suspect-views says.
fvg::SphereSetup PrepareChecked(const Args& a, const fvg::Dataset& dataset, fvg::Json& summary,
                                double* consistency_ms) {
  const fvg::SphereSetupOptions so = SetupOptions(a);
  fvg::SphereSetup setup = fvg::PrepareSphereSetup(dataset, so);
  *consistency_ms = 0.0;
  if (a.no_consistency) {
    summary["consistency"] = nullptr;
    return setup;
  }
  const fvg::Stopwatch watch;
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
  *consistency_ms = watch.ElapsedMs();  // with the set-up again when views were dropped or repaired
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

// Runs the method, step by step when it can (progress per step; the Fig. 4 snapshots).
fvg::ReconstructionResult RunMethod(const Args& a, const fvg::Reconstructor& method, const fvg::ReconstructionInput& input,
                                    std::vector<std::shared_ptr<const fvg::SurfaceSnapshot>>* snapshots) {
  const std::unique_ptr<fvg::ProgressiveReconstruction> run = method.Start(input);
  if (!run) {
    fvg::Progress progress(a.method, 1);
    fvg::ReconstructionResult r = method.Run(input);
    progress.Done(fvg::ToString(r.status));
    return r;
  }
  if (a.figures) snapshots->push_back(run->Snapshot());
  // Progress in centres (at most max_centers; usually far fewer are needed).
  fvg::Progress progress("compressing", run->Now().total, true, run->Now().unit);
  progress.SetTotalIsBound(true);
  while (!run->Done()) {
    run->Step();
    if (a.figures) snapshots->push_back(run->Snapshot());
    const fvg::ProgressiveReconstruction::Progress now = run->Now();
    progress.Step(now.done, now.note);
  }
  fvg::ReconstructionResult r = run->Finish();
  if (a.figures) snapshots->push_back(r.snapshot);
  progress.Done(r.message);
  return r;
}

void Reconstruct(const Args& a, const fvg::Dataset& dataset, fvg::Json& summary) {
  fvg::Stopwatch total;
  const std::unique_ptr<fvg::Reconstructor> method = fvg::MakeReconstructor(a.method, a.method_flags.Values());
  double consistency_ms = 0.0;
  const fvg::SphereSetup setup = PrepareChecked(a, dataset, summary, &consistency_ms);
  for (const auto& name : setup.full_views)
    fvg::LogInfo("warning: view '" + name + "' has a silhouette covering the whole image; it carves nothing");
  fvg::LogInfo("centre " + std::to_string(setup.center.x()) + " " + std::to_string(setup.center.y()) + " " +
               std::to_string(setup.center.z()) + " (" + setup.center_message + "), sphere radius " +
               std::to_string(setup.sphere.radius) + " m (" + setup.sphere.message + ")");

  // Same masks, cameras and verified bounding sphere for every method.
  fvg::ReconstructionInput input;
  input.cameras = setup.cameras;
  input.masks = setup.masks;
  input.hull_options = setup.hull->options();  // with the support plane and bounding ball the setup found
  input.hull = setup.hull;
  input.center = setup.center;
  input.radius = setup.sphere.radius;
  input.region_center = setup.region.center;
  input.region_radius = setup.region.radius;
  std::vector<std::shared_ptr<const fvg::SurfaceSnapshot>> snapshots;
  const fvg::ReconstructionResult r = RunMethod(a, *method, input, &snapshots);
  fvg::Require(fvg::HasSurface(r.status) && !r.empty(),
               a.method + " on " + a.dataset + ": " + fvg::ToString(r.status) + ": " + r.message);
  const double time_ms = setup.time_ms + r.time_ms;

  const fs::path out(a.out);
  if (r.snapshot) {
    fvg::WriteSurfacePly(out / "surface.ply", *r.snapshot, a.include_lost);
    fvg::WriteSurfaceMeshPly(out / "surface_mesh.ply", *r.snapshot);
  } else if (r.is_mesh) {
    fvg::WriteMesh(out / "surface.ply", r.mesh);
  } else {
    fvg::PointCloud cloud;
    cloud.points = r.points;
    cloud.normals = r.normals;
    fvg::WritePointCloudPly(out / "surface.ply", cloud);
  }
  if (a.figures && !snapshots.empty()) {
    const std::size_t view = static_cast<std::size_t>(std::clamp(a.figure_view, 0, static_cast<int>(setup.cameras.size()) - 1));
    const cv::Mat image = fvg::ReadViewImage(dataset, view);
    fvg::EnsureDirectory(out / "figures");
    const std::size_t n = snapshots.size();
    fvg::Json files = fvg::Json::array();
    for (std::size_t k : {std::size_t{0}, n / 4, n / 2, (3 * n) / 4, n - 1}) {
      const auto& snap = *snapshots[std::min(k, n - 1)];
      char name[64];
      std::snprintf(name, sizeof name, "figures/fig4_iteration_%03d.png", snap.iteration);
      fvg::WriteImageAtomic(out / name, DrawSnapshot(image, setup.cameras[view], snap));
      files.push_back(name);
    }
    summary["figures"] = files;
  }

  summary["method"] = a.method;
  summary["status"] = fvg::ToString(r.status);
  summary["message"] = r.message;
  summary.update(r.details);  // the method's own summary
  summary["time_ms"] = time_ms;
  summary["setup_time_ms"] = setup.time_ms;
  // What a robot waits for once the masks are in memory (no file reading or writing, figures).
  summary["latency_ms"] = setup.LatencyMs() + r.time_ms;
  summary["latency"] = {{"setup_ms", setup.LatencyMs()},
                        {"reconstruction_ms", r.time_ms},
                        {"path", "masks in memory -> hull test, centre, bounding sphere -> " + a.method + " -> surface"}};
  // setup_time_ms part by part, and what comes before it (reading, per-view masks) and beside it
  // (the consistency check, which is not part of setup_time_ms).
  summary["setup_ms"] = setup.times.ToJson();
  summary["setup_ms"]["consistency"] = consistency_ms;
  summary["total_time_ms"] = total.ElapsedMs();
  summary["outside_image"] = a.outside_image;
  summary["boundary"] = a.boundary;
  summary["poses"] = a.true_poses ? "true" : "given";
  summary["views"] = dataset.views.size();
  summary["full_silhouette_views"] = setup.full_views;
  SetupSummary(setup, summary);
  summary["surface_ply"] = "surface.ply";
  if (r.is_mesh) {
    summary["vertices"] = r.mesh.vertices.size();
    summary["faces"] = r.mesh.faces.size();
  } else {
    summary["surface_ply_contents"] = a.include_lost ? "all points, flagged by 'state'" : "fixed points only";
  }
  if (r.snapshot) {
    summary["surface_mesh_ply"] = "surface_mesh.ply";
    const fvg::Json& mesh = summary["surface_mesh"];
    if (mesh.is_object() && !mesh.value("closed", true))
      fvg::LogInfo("surface mesh: " + mesh["holes"].dump() + " holes where " + mesh["points_not_fixed"].dump() +
                   " points are not fixed");
  }
  if (r.status == fvg::ReconstructionStatus::kNotClosed) fvg::LogInfo("warning: " + a.method + ": the mesh is not closed");
  fvg::LogInfo(a.method + ": " + r.message + " in " + std::to_string(time_ms) + " ms");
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
        fvg::AddMethodOption(app, a.method);
        fvg::AddOutsideImageOption(app, a.outside_image);
        app.add_option("--boundary", a.boundary, "Silhouette outline: subpixel (blurred 0.5 level) or pixel")
            ->check(CLI::IsMember({"subpixel", "pixel"}))->capture_default_str();
        app.add_option("--sphere-margin", a.margin, "Bounding-sphere safety margin epsilon (relative)")->capture_default_str();
        app.add_flag("--true-poses", a.true_poses, "Use cam_from_world_true where the dataset has it");
        app.add_flag("--include-lost", a.include_lost, "Also write lost/unfinished points (flagged by 'state')");
        app.add_flag("--figures", a.figures, "Write Fig. 4-like PNGs of intermediate steps into figures/");
        app.add_option("--figure-view", a.figure_view, "View index drawn in the figures")->capture_default_str();
        fvg::AddCenterMethodOption(app, a.center);
        app.add_flag("--no-consistency", a.no_consistency, "Skip the silhouette consistency check");
        fvg::AddSuspectViewsOption(app, a.suspects);
        fvg::AddTablePlaneOption(app, a.table_plane);
        a.method_flags.Add(app);  // every registered method's options (--ns, --threads, --voxel-resolution, ...)
      },
      [&] {
        fvg::ParseOptionValues([&] {  // bad values are command-line errors (exit 2), found before any work
          fvg::ParseOutsideImagePolicy(a.outside_image);
          fvg::ParseSilhouetteBoundary(a.boundary);
          fvg::MakeReconstructor(a.method, a.method_flags.Values());  // the method's options, in its words
        });
        const fvg::Dataset dataset = fvg::ReadDataset(a.dataset);
        a.out = fvg::OpenOutputFolder(a.out).string();  // written there; --out changes only on success
        fvg::Json summary;
        summary["dataset"] = fs::absolute(dataset.root).string();
        Reconstruct(a, dataset, summary);
        fvg::WriteSummary(a.out, "fvg-reconstruct", summary);
      });
}
