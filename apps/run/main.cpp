// fvg-run: the whole method end to end (stages 1-10).
//   fvg-run --object NAME-or-MESH --out DIR   render -> silhouettes -> centre -> (pose refinement)
//                                             -> reconstruction || planning -> trajectories
//   fvg-run --dataset DIR --out DIR           real data: from the silhouettes on
// Writes dataset/ (simulation), silhouettes/, surface.ply, grasp.json, trajectories.json,
// trajectories.ply, figures/*.png, report.html and summary.json (wall time of the run and of each stage).
#include <string>
#include <tuple>
#include <vector>

#include "fvg/app/app.h"
#include "fvg/core/error.h"
#include "fvg/core/progress.h"
#include "fvg/methods/method_flags.h"
#include "fvg/pipeline/pipeline.h"

int main(int argc, char** argv) {
  fvg::PipelineOptions options;
  std::string mode = "threaded", masks, threshold_mode,
              outside = fvg::ToString(options.hull.outside_image), center = fvg::ToString(options.center),
              suspects = "keep", table_plane = fvg::ToString(options.table_plane);
  std::string objective = fvg::ToString(options.planner.objective);
  std::vector<double> offset;
  bool no_centring = false, no_figures = false;
  // The planner follows the surface step by step: the methods that grow it so (the sphere methods).
  const auto progressive = [](const fvg::Reconstructor& m) { return m.GetTraits().progressive; };
  fvg::MethodFlags method_flags;
  double pose_error_mm = 0.0;

  fvg::SilhouetteOptions sil;
  bool fill_holes = false;
  sil.threshold = options.silhouette.threshold;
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
    fvg::AddMethodOption(app, options.method, progressive);
    method_flags.Add(app, progressive);  // their options (--ns, --max-centers, --tolerance-px, ...)
    app.add_option("--hand", options.hand_file, "Hand description (JSON; default: three-finger hand)");
    fvg::AddGraspThresholdOptions(app, options.planner.max_cei_deg, options.planner.max_eegi_deg);
    fvg::AddNormalMarginOption(app, options.planner.wrench.normal_margin_deg);
    fvg::AddFrictionOption(app, options.planner.wrench.friction);
    fvg::AddObjectiveOption(app, objective, fvg::PlannerObjectiveNames());
    app.add_option("--table-clearance", options.table_clearance,
                   "Lowest contact height above the table (m) when the table plane is on")->capture_default_str();
    app.add_option("--floating-distance", options.trajectories.floating_distance, "Finger floating distance (m)")
        ->capture_default_str();
    // simulation
    app.add_option("--width", options.intrinsics.width, "Simulation: image width")->capture_default_str();
    app.add_option("--height", options.intrinsics.height, "Simulation: image height")->capture_default_str();
    app.add_option("--fx", options.intrinsics.fx, "Simulation: focal length (px; fy = fx)")->capture_default_str();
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
    // No default shown for --threshold: it is the input's (fixed for the rendered scene of
    // --object, auto for --dataset, as fvg-silhouettes).
    std::tie(threshold_flag, threshold_value_flag) = fvg::AddThresholdOptions(app, threshold_mode, sil.threshold);
    threshold_flag->default_str("")->description(threshold_flag->get_description() +
                                                 " (default: fixed for --object, auto for --dataset)");
    dilate_flag = app.add_option("--dilate", sil.dilate_iterations, "Dilation iterations (the classic recipe form)")
                      ->capture_default_str();
    erode_flag = app.add_option("--erode", sil.erode_iterations, "Erosion iterations")->capture_default_str();
    app.add_flag("--fill-holes", fill_holes, "Fill holes of the silhouettes");
    fvg::AddSuspectViewsOption(app, suspects);
    fvg::AddOutsideImageOption(app, outside);
    fvg::AddCenterMethodOption(app, center);
    fvg::AddTablePlaneOption(app, table_plane);
    app.add_flag("--no-figures", no_figures, "Do not draw figures");
    app.add_option("--figure-width", options.figure_width, "Figure width (px)")->capture_default_str();
    app.add_option("--figure-height", options.figure_height, "Figure height (px)")->capture_default_str();
  };

  auto run = [&] {
    fvg::ParseOptionValues([&] {  // bad values are command-line errors (exit 2)
    options.mode = fvg::ParseExecutionMode(mode);
    options.planner.objective = fvg::ParsePlannerObjective(objective);
    options.method_options = method_flags.Values();
    options.intrinsics.fy = options.intrinsics.fx;
    options.intrinsics.cx = 0.5 * (options.intrinsics.width - 1);
    options.intrinsics.cy = 0.5 * (options.intrinsics.height - 1);
    options.pose_error.translation_m = pose_error_mm * 1e-3;
    if (offset.size() == 2) options.initial_offset_xy = Eigen::Vector2d(offset[0], offset[1]);
    options.centering_enabled = !no_centring;
    options.figures = !no_figures;
    options.progress = !fvg::Quiet();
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
    options.hull.outside_image = fvg::ParseOutsideImagePolicy(outside);
    if (!masks.empty()) {
      options.mask_source = fvg::ParseMaskSource(masks);
    } else {
      options.mask_source = options.object.empty() ? fvg::MaskSource::kAuto : fvg::MaskSource::kExtract;
    }
    options.table_plane = fvg::ParseTablePlaneChoice(table_plane);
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
