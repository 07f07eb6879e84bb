// fvg-run: the whole method end to end (stages 1-10).
//   fvg-run --object NAME-or-MESH --out DIR   render -> silhouettes -> centre -> (pose refinement)
//                                             -> reconstruction || planning -> trajectories
//   fvg-run --dataset DIR --out DIR           real data: from the silhouettes on
// Writes dataset/ (simulation), silhouettes/, surface.ply, grasp.json, trajectories.json,
// trajectories.ply, figures/*.png, report.html and summary.json (wall time of the run and of each stage).
#include <string>
#include <vector>

#include "fvg/app/app.h"
#include "fvg/core/error.h"
#include "fvg/core/progress.h"
#include "fvg/pipeline/pipeline.h"

int main(int argc, char** argv) {
  fvg::PipelineOptions options;
  std::string mode = "threaded", masks, compression_mode = "sphere", threshold_mode, outside, center = "deepest", suspects = "keep", table_plane = "auto";
  std::string objective = fvg::ToString(options.planner.objective);
  std::vector<double> offset;
  bool no_centring = false, no_figures = false, quiet_progress = false;
  int ns = 6000;
  double pose_error_mm = 0.0;

  fvg::SilhouetteOptions sil;
  bool fill_holes = false;
  CLI::Option *threshold_flag = nullptr, *threshold_value_flag = nullptr, *dilate_flag = nullptr, *erode_flag = nullptr;
  auto configure = [&](CLI::App& app) {
    auto* input = app.add_option_group("input", "what to run on");
    input->add_option("--object", options.object,
                      "Simulation: built-in shape (sphere, smooth-prism, cylinder, ...) or a mesh file (metres)");
    input->add_option("--dataset", options.dataset, "Real data: a dataset folder (dataset.json)");
    input->require_option(1);
    app.add_option("--out", options.out_dir, "Output folder")->required();
    app.add_option("--mode", mode, "Concurrency: threaded (default) or lock-step (reproducible)")
        ->check(CLI::IsMember({"threaded", "lock-step", "lockstep"}))->capture_default_str();
    app.add_flag("--compare-modes", options.compare_modes,
                 "Also run the other mode on the same input and report the differences");
    app.add_option("--ns", ns, "Points of the reconstruction sphere")
        ->check(fvg::WithinLimit(1, fvg::limits::kSpherePoints))->capture_default_str();
    app.add_option("--method", compression_mode, "Sphere compression: sphere (fast, default) or sphere-paper (the paper as written)")
        ->check(CLI::IsMember({"sphere", "sphere-paper"}))->capture_default_str();
    app.add_option("--hand", options.hand_file, "Hand description (JSON; default: three-finger hand)");
    app.add_option("--max-cei", options.planner.max_cei_deg, "Phi_CEI (deg)")->capture_default_str();
    app.add_option("--max-eegi", options.planner.max_eegi_deg, "Phi_EEGI (deg)")->capture_default_str();
    app.add_option("--objective", objective,
                   "Planner ranking: lexicographic (forces first, then the prism), paper-area (the paper's rule) or penalized")
        ->check(CLI::IsMember(fvg::PlannerObjectiveNames()))->capture_default_str();
    app.add_option("--table-clearance", options.table_clearance,
                   "Lowest contact height above the table (m) when the table plane is on")->capture_default_str();
    app.add_option("--floating-distance", options.trajectories.floating_distance, "Finger floating distance (m)")
        ->capture_default_str();
    // simulation
    app.add_option("--width", options.intrinsics.width, "Simulation: image width")->capture_default_str();
    app.add_option("--height", options.intrinsics.height, "Simulation: image height")->capture_default_str();
    app.add_option("--focal", options.intrinsics.fx, "Simulation: focal length (px)")->capture_default_str();
    app.add_option("--n1", options.stations.n1, "Simulation: views on ring 1")->capture_default_str();
    app.add_option("--n2", options.stations.n2, "Simulation: views on ring 2")->capture_default_str();
    app.add_option("--alpha1", options.stations.alpha1_deg, "Simulation: ring 1 angle (deg)")->capture_default_str();
    app.add_option("--alpha2", options.stations.alpha2_deg, "Simulation: ring 2 angle (deg)")->capture_default_str();
    app.add_option("--distance", options.stations.distance, "Simulation: camera distance to the centre (m)")
        ->capture_default_str();
    app.add_option("--noise-sigma", options.noise_sigma, "Simulation: image noise (grey levels)")->capture_default_str();
    app.add_option("--pose-error-deg", options.pose_error.rotation_deg, "Simulation: pose error (deg per view)")
        ->capture_default_str();
    app.add_option("--pose-error-mm", pose_error_mm, "Simulation: pose error (mm per view)")->capture_default_str();
    app.add_option("--seed", options.seed, "Simulation: random seed")->capture_default_str();
    app.add_option("--scale", options.object_options.scale, "Simulation: object scale")->capture_default_str();
    app.add_option("--yaw", options.object_options.yaw_deg, "Simulation: object yaw (deg)")->capture_default_str();
    app.add_option("--initial-offset", offset,
                   "Simulation: initial camera offset x,y (m) from the object for detection")->delimiter(',')->expected(2);
    app.add_option("--initial-height", options.initial_height, "Simulation: initial camera height (m)")
        ->capture_default_str();
    app.add_flag("--no-centring", no_centring, "Simulation: skip detection and centring (stations around the mesh)");
    app.add_flag("--refine-poses", options.refine_poses, "Refine the camera poses (Ceres) before reconstruction");
    // silhouettes
    app.add_option("--masks", masks, "Silhouettes: extract (blob analysis), given (dataset masks) or auto "
                                     "(default: extract for --object, auto for --dataset)")
        ->check(CLI::IsMember({"auto", "extract", "given"}));
    threshold_flag = app.add_option("--threshold-mode", threshold_mode,
                                    "Blob analysis threshold: auto, fixed, otsu, colour-key (default: fixed for "
                                    "--object, auto for --dataset, as fvg-silhouettes)");
    threshold_value_flag = app.add_option("--threshold", sil.threshold, "Fixed threshold (grey level)")->capture_default_str();
    dilate_flag = app.add_option("--dilate", sil.dilate_iterations, "Dilation iterations (the classic recipe form)");
    erode_flag = app.add_option("--erode", sil.erode_iterations, "Erosion iterations");
    app.add_flag("--fill-holes", fill_holes, "Fill holes of the silhouettes");
    app.add_option("--suspect-views", suspects,
                   "--dataset: views whose mask carves away what every other view keeps: keep, drop or repair")
        ->check(CLI::IsMember({"keep", "drop", "repair"}))->capture_default_str();
    app.add_option("--outside-image", outside,
                   "A pixel outside the image counts as: inside, outside, ignore (default: inside for --object, "
                   "ignore for --dataset, as fvg-reconstruct)");
    app.add_option("--center", center, "Compression centre: deepest or centroid-rays")
        ->check(CLI::IsMember({"deepest", "centroid-rays"}))->capture_default_str();
    app.add_option("--max-centers", options.coverage.max_centers,
                   "Centres at most, for hulls that are not star-shaped around one")
        ->check(CLI::Range(1, 64))->capture_default_str();
    app.add_option("--table-plane", table_plane,
                   "Bound the visual hull by the table z = 0: auto (on for --object, off for --dataset), on, off")
        ->check(CLI::IsMember({"auto", "on", "off"}))->capture_default_str();
    app.add_flag("--no-figures", no_figures, "Do not draw figures");
    app.add_option("--figure-width", options.figure_width, "Figure width (px)")->capture_default_str();
    app.add_option("--figure-height", options.figure_height, "Figure height (px)")->capture_default_str();
    app.add_flag("--no-progress", quiet_progress, "No per-iteration progress lines");
  };

  auto run = [&] {
    fvg::ParseOptionValues([&] {  // bad values are command-line errors (exit 2)
    options.mode = fvg::ParseExecutionMode(mode);
    options.planner.objective = fvg::ParsePlannerObjective(objective);
    options.compression.ns = ns;
    options.compression.mode = fvg::ParseCompressionMode(compression_mode);
    options.intrinsics.fy = options.intrinsics.fx;
    options.intrinsics.cx = 0.5 * (options.intrinsics.width - 1);
    options.intrinsics.cy = 0.5 * (options.intrinsics.height - 1);
    options.pose_error.translation_m = pose_error_mm * 1e-3;
    if (offset.size() == 2) options.initial_offset_xy = Eigen::Vector2d(offset[0], offset[1]);
    options.centering_enabled = !no_centring;
    options.figures = !no_figures;
    options.progress = !quiet_progress;
    // Silhouette flags apply to the input's own defaults (simulation: the fixed threshold of the
    // rendered scene; datasets: fvg-silhouettes' photo defaults).
    fvg::SilhouetteOptions& target = options.object.empty() ? options.dataset_silhouette : options.silhouette;
    if (threshold_flag->count() > 0) target.threshold_mode = fvg::ParseThresholdMode(threshold_mode);
    if (threshold_value_flag->count() > 0) target.threshold = sil.threshold;
    if (dilate_flag->count() > 0 || erode_flag->count() > 0) {
      target.dilate_iterations = sil.dilate_iterations;
      target.erode_iterations = sil.erode_iterations;
      target.closing_fraction = target.margin_fraction = target.small_hole_fraction = 0.0;
      target.blob_fraction = 1.0;
    }
    if (fill_holes) target.fill_holes = true;
    options.suspect_views = fvg::ParseSuspectAction(suspects);
    options.center = fvg::ParseCenterChoice(center);
    options.hull.outside_image =
        fvg::ParseOutsideImagePolicy(!outside.empty() ? outside : (options.object.empty() ? "ignore" : "inside"));
    if (!masks.empty()) {
      options.mask_source = fvg::ParseMaskSource(masks);
    } else {
      options.mask_source = options.object.empty() ? fvg::MaskSource::kAuto : fvg::MaskSource::kExtract;
    }
    if (table_plane != "auto") options.table_plane = table_plane == "on";
    std::string why;
    fvg::Require(options.Check(&why), "", why);
    });
    options.log = [](const std::string& line) { fvg::LogInfo(line); };
    // Everything, the report last, goes into the output transaction's folder: a run that fails
    // late leaves --out as it was, and a reused --out holds no report of an earlier run.
    const std::filesystem::path out = options.out_dir;
    options.out_dir = fvg::OpenOutputFolder(out);
    const fvg::PipelineResult result = fvg::RunPipeline(options);
    fvg::WriteSummary(options.out_dir, "fvg-run", result.summary);
    const auto& g = result.run.planner.grasp;
    fvg::LogInfo("grasp: " + std::string(fvg::ToString(result.run.planner.status)) + ", CEI " +
                 std::to_string(g.geometry.cei_deg) + " deg, EEGI " + std::to_string(g.geometry.eegi_deg) +
                 " deg, prism area " + std::to_string(g.geometry.prism_area) + " m^2, eps " +
                 std::to_string(g.wrench.epsilon_l1) + "; whole run " + std::to_string(result.total_ms) + " ms");
    fvg::LogInfo("open " + (out / "report.html").string());
  };
  return fvg::RunApp("fvg-run", "Floating Visual Grasp end to end: render or read a dataset, reconstruct by sphere "
                                "compression and plan a three-finger grasp in parallel, write figures and a report",
                     argc, argv, configure, run);
}
