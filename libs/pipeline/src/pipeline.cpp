#include "fvg/pipeline/pipeline.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

#include "fvg/core/demand.h"
#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/core/parallel.h"
#include "fvg/core/progress.h"
#include "fvg/eval/grasp_truth.h"
#include "fvg/grasp/grasp_json.h"
#include "fvg/io/image_io.h"
#include "outputs.h"
#include "fvg/recon/surface_io.h"
#include "fvg/sim/render_dataset.h"
#include "fvg/sim/scene.h"

namespace fvg {

MaskSource ParseMaskSource(const std::string& text) {
  if (text == "auto") return MaskSource::kAuto;
  if (text == "extract") return MaskSource::kExtract;
  if (text == "given") return MaskSource::kGiven;
  throw Error("unknown mask source '" + text + "' (expected auto, extract or given)");
}

std::string ToString(MaskSource source) {
  switch (source) {
    case MaskSource::kAuto: return "auto";
    case MaskSource::kExtract: return "extract";
    case MaskSource::kGiven: return "given";
  }
  return "unknown";
}

PipelineOptions::PipelineOptions() {
  intrinsics = DefaultIntrinsics();
  silhouette = CenteringOptions::DefaultSilhouette();
}

bool PipelineOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  std::string s;
  if (object.empty() == dataset.empty()) return fail("give exactly one of --object and --dataset");
  if (!object.empty()) {
    if (!intrinsics.IsValid(&s)) return fail("camera: " + s);
    if (!stations.Check(&s)) return fail("stations: " + s);
    if (!object_options.Check(&s)) return fail("object: " + s);
    if (!pose_error.Check(&s)) return fail("pose error: " + s);
    if (centering_enabled && !centering.Check(&s)) return fail(s);
    if (!(initial_height > 0)) return fail("the initial camera height must be positive");
    if (!(noise_sigma >= 0)) return fail("image noise must be >= 0");
  }
  if (!silhouette.Check(&s)) return fail("silhouette options: " + s);
  if (!dataset_silhouette.Check(&s)) return fail("silhouette options: " + s);
  if (refine_poses && !refinement.Check(&s)) return fail("pose refinement: " + s);
  if (!hull.Check(&s)) return fail("visual hull: " + s);
  if (!bounding.Check(&s)) return fail("bounding sphere: " + s);
  try {
    CheckMethodOptionNames(method_options);
    const std::unique_ptr<Reconstructor> m = MakeReconstructor(method, method_options);
    if (!m->GetTraits().progressive) {
      std::string progressive;
      for (const std::string& name : ReconstructorNames())
        if (MakeReconstructor(name)->GetTraits().progressive) progressive += (progressive.empty() ? "" : ", ") + name;
      return fail("method " + method + " does not grow its surface step by step, which the planner follows "
                  "(a progressive method: " + progressive + ")");
    }
  } catch (const Error& e) {
    return fail(std::string("reconstruction: ") + e.what());
  }
  if (!planner.Check(&s)) return fail("planner: " + s);
  if (!trajectories.Check(&s)) return fail("trajectories: " + s);
  if (!grasp_truth.Check(&s)) return fail(s);
  if (!accuracy.Check(&s)) return fail("accuracy: " + s);
  for (const double tau : accuracy_tau_m)
    if (!(tau > 0)) return fail("accuracy: F-score distances must be > 0");
  if (figures && (figure_width < 320 || figure_height < 240)) return fail("figures must be at least 320 x 240");
  if (figures && (figure_width > 16384 || figure_height > 16384)) return fail("figures must be at most 16384 x 16384");
  return true;
}

std::size_t PlanningRun::points_lost() const {
  return reconstruction.details.value("points_lost", std::size_t{0});
}

std::size_t PlanningRun::sphere_points() const {
  const std::size_t surface = stats.final_snapshot ? stats.final_snapshot->positions.size() : 0;
  return reconstruction.details.value("main_rays", surface);
}

Json PlanningRun::ToJson() const {
  Json j = stats.ToJson();
  j["planner_status"] = fvg::ToString(planner.status);
  j["planner_message"] = planner.message;
  const auto& g = planner.grasp;
  j["cei_deg"] = g.geometry.cei_deg;
  j["eegi_deg"] = g.geometry.eegi_deg;
  j["prism_area"] = g.geometry.prism_area;
  j["epsilon_l1"] = g.wrench.epsilon_l1;
  j["force_closure"] = g.wrench.force_closure;
  j["torque_scale_m"] = planner.torque_scale;
  j["acceptable"] = g.acceptable;
  j["contact_grid_indices"] = g.indices();
  j["planner_moves"] = planner.moves;
  j["planner_targets"] = planner.targets.size();
  // The method's own summary, with what every method reports (as fvg-reconstruct's summary.json).
  Json r = reconstruction.details;
  r["method"] = reconstruction.method;
  r["status"] = fvg::ToString(reconstruction.status);
  r["message"] = reconstruction.message;
  r["time_ms"] = reconstruction.time_ms;
  r["points_fixed"] = reconstruction.points.size();
  j["reconstruction"] = std::move(r);
  return j;
}

Json LatencyBreakdown::ToJson() const {
  return {{"total_ms", total_ms()},
          {"silhouettes_ms", silhouettes_ms},
          {"silhouettes_include_reading", silhouettes_include_reading},
          {"setup_ms", setup_ms},
          {"planning_ms", planning_ms},
          {"reconstruction_ms", reconstruction_ms},
          {"planner_initialize_ms", planner_initialize_ms},
          {"planner_final_update_ms", planner_final_update_ms},
          {"path", "images in memory -> silhouettes -> hull test, centre, bounding sphere -> "
                   "compression || planning -> final grasp"}};
}

namespace {

// LocalGraspPlanner as the consumer side of the two threads.
class PlannerConsumer : public SurfaceConsumer {
 public:
  explicit PlannerConsumer(LocalGraspPlanner* planner) : planner_(planner) {}
  void Initialize(std::shared_ptr<const SurfaceSnapshot> snapshot) override { planner_->Initialize(*snapshot); }
  void Update(std::shared_ptr<const SurfaceSnapshot> snapshot) override {
    if (!planner_->Finished()) planner_->Update(*snapshot);
  }

 private:
  LocalGraspPlanner* planner_;
};

}  // namespace

namespace {

// A temporary work folder when the caller wants no outputs (removed at the end).
class WorkDir {
 public:
  explicit WorkDir(const std::filesystem::path& out) {
    if (!out.empty()) {
      path_ = out;
      EnsureDirectory(path_);
      return;
    }
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("fvg-run-" + std::to_string(rd()) + "-" + std::to_string(rd()));
    EnsureDirectory(path_);
    temporary_ = true;
  }
  ~WorkDir() {
    if (temporary_) {
      std::error_code ec;
      std::filesystem::remove_all(path_, ec);
    }
  }
  const std::filesystem::path& path() const { return path_; }
  bool temporary() const { return temporary_; }

 private:
  std::filesystem::path path_;
  bool temporary_ = false;
};

std::string Ms(double ms) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(ms < 10 ? 2 : 1);
  s << ms << " ms";
  return s.str();
}

// The views, their point test and the verified sphere, as every method of the registry takes them.
struct PlanningInput {
  ReconstructionInput reconstruction;
  std::optional<double> table_z;  // height of the table that bounds the hull, when one does
};

PlanningRun RunPlanning(ExecutionMode mode, const PlanningInput& input, const PipelineOptions& options,
                        const HandModel& hand, bool keep_snapshots) {
  const Stopwatch setup;
  const std::unique_ptr<Reconstructor> method = MakeReconstructor(options.method, options.method_options);
  const std::unique_ptr<ProgressiveReconstruction> reconstruction = method->Start(input.reconstruction);
  FVG_DEMAND(reconstruction != nullptr, "PipelineOptions::Check lets only progressive methods through");
  const std::optional<double>& table_z = input.table_z;
  LocalPlannerOptions planner_options = options.planner;
  // Fingertips cannot reach the part of the object that rests on the table.
  if (table_z)
    planner_options.min_contact_height = std::max(planner_options.min_contact_height, *table_z + options.table_clearance);
  LocalGraspPlanner planner(hand, planner_options);
  PlannerConsumer consumer(&planner);
  ConcurrentOptions concurrent;
  concurrent.mode = mode;
  concurrent.keep_snapshots = keep_snapshots;
  // Progress in the method's units (sphere methods: centres, at most max-centers, usually far
  // fewer). on_published runs on the thread that steps the method, so Now() may be asked there.
  const ProgressiveReconstruction::Progress start = reconstruction->Now();
  auto progress = std::make_shared<Progress>(options.method + ", " + ToString(mode), start.total, options.progress,
                                             start.unit);
  progress->SetTotalIsBound(true);
  const ProgressiveReconstruction* stepped = reconstruction.get();
  concurrent.on_published = [progress, stepped](const SurfaceSnapshot& s) {
    std::size_t fixed = 0;
    for (const auto state : s.states) fixed += state == PointState::kFixed;
    const ProgressiveReconstruction::Progress now = stepped->Now();
    progress->Step(std::min(now.done, now.total), now.note + ", " + std::to_string(fixed) + " points fixed");
  };
  PlanningRun run;
  run.mode = mode;
  run.setup_ms = setup.ElapsedMs();
  run.stats = RunReconstructionAndPlanning(*reconstruction, consumer, concurrent);
  run.planner = planner.Result();
  run.reconstruction = reconstruction->Finish();
  run.trajectories = PlanFingerTrajectories(run.planner, hand, options.trajectories);
  for (const auto& t : run.trajectories) run.finger_paths.push_back(t.Path());
  return run;
}

bool run_has_fixed_points(const PlanningRun& run) {
  if (run.stats.final_snapshot == nullptr) return false;
  for (const auto state : run.stats.final_snapshot->states)
    if (state == PointState::kFixed) return true;
  return false;
}

// The fixed points of the final surface (with their normals) against the true mesh.
ReconstructionAccuracy MeasureAccuracy(const SurfaceSnapshot& surface, const TriangleMesh& truth,
                                       const std::string& truth_name, const PipelineOptions& options) {
  std::vector<Eigen::Vector3d> points, normals;
  FixedSurfacePoints(surface, &points, &normals);
  ReconstructionAccuracy a;
  a.truth = truth_name;
  a.points = points.size();
  a.comparison = ComparePoints(points, normals, truth, options.accuracy);
  for (const double tau : options.accuracy_tau_m) {
    ReconstructionAccuracy::AtDistance at;
    at.tau_m = tau;
    at.fscore = FScore(a.comparison.result_to_truth_distances, a.comparison.truth_to_result_distances, tau,
                       &at.precision, &at.recall);
    a.at_distance.push_back(at);
  }
  return a;
}

}  // namespace

PipelineResult RunPipeline(const PipelineOptions& options) {
  std::string why;
  Require(options.Check(&why), why);
  const Stopwatch total;
  PipelineResult result;
  auto log = [&](const std::string& line) {
    if (options.log) options.log(line);
  };
  auto stage = [&](const std::string& name, const std::function<void()>& work) {
    log(name + " ...");
    const Stopwatch watch;
    try {
      work();
    } catch (const Error& e) {
      throw Error(name + ": " + e.what());
    }
    result.stages.push_back({name, watch.ElapsedMs()});
    log(name + " done in " + Ms(result.stages.back().ms));
  };
  const WorkDir work(options.out_dir);
  const bool write = !options.out_dir.empty();

  stage("hand", [&] {
    result.hand = options.hand_file.empty() ? MakeTriFingerHand() : ReadHandModel(options.hand_file);
    std::string why_hand;
    Require(result.hand.Check(&why_hand), "hand: ", why_hand);
  });

  // ---- Acquisition: simulation or a dataset folder ----
  std::unique_ptr<Renderer> renderer;
  if (!options.object.empty()) {
    result.input = options.object;
    stage("scene", [&] {
      Scene scene;
      scene.object = MakeObject(options.object, options.object_options);
      if (options.refine_poses) {
        // Features for the pose refinement: textured object and table.
        scene.texture.kind = TextureKind::kNoise;
        scene.table_texture.kind = TextureKind::kNoise;
      }
      result.ground_truth = scene.object;
      renderer = std::make_unique<Renderer>(std::move(scene));
    });
    const TriangleMesh& mesh = *result.ground_truth;
    const Eigen::Vector3d box_center = 0.5 * (mesh.BoundingMin() + mesh.BoundingMax());
    Eigen::Vector3d station_center = box_center;
    if (options.centering_enabled) {
      stage("centring", [&] {
        const Camera initial = DownLookingCamera(
            options.intrinsics,
            Eigen::Vector3d(box_center.x() + options.initial_offset_xy.x(),
                            box_center.y() + options.initial_offset_xy.y(), options.initial_height));
        RenderOptions render;
        render.noise_sigma = options.noise_sigma;
        render.noise_seed = options.seed;
        const ImageSource source = [&](const Camera& camera) {
          return renderer->RenderView(camera, render).image;
        };
        result.centering = CenterOnObject(source, initial, options.centering);
        if (!result.centering->Converged()) throw Error(result.centering->message);
        log(result.centering->message);
        station_center = result.centering->rough_center;
      });
    }
    stage("render", [&] {
      const std::vector<Station> stations = PaperStations(options.stations, station_center);
      RenderDatasetOptions render;
      render.intrinsics = options.intrinsics;
      render.render.noise_sigma = options.noise_sigma;
      render.pose_error = options.pose_error;
      render.seed = options.seed;
      render.progress = options.progress;
      render.scene_description = {{"object", options.object},
                                  {"station_center", ToJson(station_center)},
                                  {"generator", "fvg-run"}};
      result.dataset = RenderDataset(*renderer, stations, render, work.path() / "dataset").dataset;
    });
  } else {
    result.input = options.dataset.string();
    stage("read_dataset", [&] {
      result.dataset = ReadDataset(options.dataset);
      Require(result.dataset.views.size() >= 2, options.dataset.string() + ": at least two views are needed");
      const auto gt = result.dataset.GroundTruthMeshPath();
      if (!gt.empty() && std::filesystem::exists(gt)) result.ground_truth = ReadMesh(gt);
    });
  }

  // ---- Silhouettes ----
  std::vector<cv::Mat> masks;
  stage("silhouettes", [&] {
    const Dataset& ds = result.dataset;
    MaskSource source = options.mask_source;
    if (source == MaskSource::kAuto) source = ds.AllViewsHaveMasks() ? MaskSource::kGiven : MaskSource::kExtract;
    if (!options.dataset.empty()) {
      // Real data: as fvg-silhouettes does it (automatic threshold, holes across views,
      // consistency of every view with the others).
      if (source == MaskSource::kGiven)
        for (std::size_t i = 0; i < ds.views.size(); ++i)
          Require(ds.HasMask(i), "view " + ds.views[i].name + " has no mask (use --masks extract)");
      DatasetSilhouetteOptions so;
      so.image = options.dataset_silhouette;
      so.from_images = source == MaskSource::kExtract;
      so.suspects = options.suspect_views;
      so.setup.hull = options.hull;
      so.progress = options.progress;
      const Stopwatch watch;
      DatasetSilhouettes computed = ComputeDatasetSilhouettes(ds, so);
      result.latency.silhouettes_ms = watch.ElapsedMs();
      result.latency.silhouettes_include_reading = true;
      for (const std::string& note : computed.notes) log("note: " + note);
      if (computed.consistency) {
        for (const std::string& line : SuspectLines(*computed.consistency)) log("warning: " + line);
        result.consistency = computed.consistency;
      }
      Dataset kept = ds;
      kept.views.clear();
      for (std::size_t i = 0; i < ds.views.size(); ++i) {
        if (std::find(computed.dropped.begin(), computed.dropped.end(), i) != computed.dropped.end()) continue;
        kept.views.push_back(ds.views[i]);
        result.silhouettes.push_back(std::move(computed.silhouettes[i]));
      }
      result.dataset = std::move(kept);
    } else {
      // Read every view, then extract (or analyse) them in parallel: the latency counts the
      // extraction, not the reading.
      const std::size_t n = ds.views.size();
      std::vector<cv::Mat> inputs(n);
      for (std::size_t i = 0; i < n; ++i) {
        if (source == MaskSource::kGiven) {
          Require(ds.HasMask(i), "view " + ds.views[i].name + " has no mask (use --masks extract)");
          inputs[i] = ReadViewMask(ds, i);
        } else {
          inputs[i] = ReadViewImage(ds, i);
        }
      }
      std::vector<Silhouette> extracted(n);
      const Stopwatch watch;
      ForEachInParallel(n, [&](std::size_t i) {
        extracted[i] = source == MaskSource::kGiven ? AnalyzeMask(inputs[i], SilhouetteOptions::NoCleaning())
                                                    : ExtractSilhouette(inputs[i], options.silhouette);
      });
      result.latency.silhouettes_ms += watch.ElapsedMs();
      Progress progress("silhouettes", n, options.progress, "views");
      for (std::size_t i = 0; i < n; ++i) {
        const std::string file = source == MaskSource::kGiven ? ds.MaskPath(i).string() : ds.ImagePath(i).string();
        Require(!extracted[i].empty(), file + ": empty silhouette (no object found in view " + ds.views[i].name + ")");
        result.silhouettes.push_back(std::move(extracted[i]));
        progress.Step(i + 1, ds.views[i].name);
      }
    }
    const Dataset& used = result.dataset;
    for (std::size_t i = 0; i < used.views.size(); ++i) {
      const auto& view = used.views[i];
      const Silhouette& s = result.silhouettes[i];
      Require(s.area_px < 0.98 * view.camera.width * view.camera.height,
              (used.HasMask(i) ? used.MaskPath(i) : used.ImagePath(i)).string() +
                  ": the silhouette fills the whole image (view " + view.name + ")");
      masks.push_back(s.mask);
    }
    result.cameras = used.GivenCameras();
    if (write) WriteSilhouetteDataset(used, result.silhouettes, work.path() / "silhouettes");
  });

  // ---- Pose refinement ----
  if (options.refine_poses) {
    stage("pose_refinement", [&] {
      std::vector<cv::Mat> images;
      for (std::size_t i = 0; i < result.dataset.views.size(); ++i) images.push_back(ReadViewImage(result.dataset, i));
      const PoseRefinementResult refined = RefinePoses(result.cameras, images, masks, options.refinement);
      result.refinement = refined.summary;
      log("pose refinement: " + refined.summary.message);
      if (refined.Refined()) {
        for (std::size_t i = 0; i < result.cameras.size(); ++i) {
          result.cameras[i].cam_from_world = refined.cam_from_world[i];
          result.dataset.views[i].cam_from_world = refined.cam_from_world[i];
        }
      }
    });
  }

  // ---- Centre and bounding sphere ----
  PlanningInput planning;
  stage("center", [&] {
    // Simulation: the table z = 0 unless --table-plane off. A dataset: the table it states
    // (fvg-render's scene.table), or z = 0 with --table-plane on.
    std::optional<Eigen::Vector4d> plane;
    if (!options.object.empty()) {
      if (options.table_plane != TablePlaneChoice::kOff) plane = Eigen::Vector4d(0.0, 0.0, 1.0, 0.0);
    } else {
      plane = ChooseSupportPlane(options.table_plane, result.dataset);
    }
    result.table_plane = plane.has_value();
    if (plane) planning.table_z = -(*plane)[3];
    // The same set-up as fvg-reconstruct: centre inside the hull (deepest point by default),
    // verified sphere, the dataset's own sphere when the silhouettes bound none.
    SphereSetupOptions so;
    so.hull = options.hull;
    if (plane) {
      so.hull.support_plane = plane;
      log("table plane z = " + std::to_string(*planning.table_z) + " bounds the visual hull (nothing below the table is object)");
    }
    so.sphere = options.bounding;
    so.center = options.center;
    if (!options.dataset.empty()) so.known_sphere = DatasetSphere(result.dataset);
    std::vector<std::string> names;
    for (const auto& v : result.dataset.views) names.push_back(v.name);
    const SphereSetup setup = PrepareSphereSetup(result.cameras, masks, names, so);
    result.latency.setup_ms = setup.LatencyMs();
    result.center = setup.center;
    result.center_rms_ray_distance = setup.center_rms_ray_distance;
    result.center_method = setup.center_method;
    result.center_message = setup.center_message;
    result.sphere = setup.sphere;
    ReconstructionInput& input = planning.reconstruction;
    input.cameras = result.cameras;
    input.masks = masks;
    input.hull_options = so.hull;
    input.hull = setup.hull;
    input.center = setup.center;
    input.radius = setup.sphere.radius;
    std::ostringstream msg;
    msg << "centre (" << result.center.transpose() << "): " << setup.center_message << "; bounding sphere radius "
        << result.sphere.radius << " m (" << result.sphere.message << ")";
    log(msg.str());
  });

  // ---- Reconstruction || planning ----
  stage("reconstruction_and_planning", [&] {
    result.run = RunPlanning(options.mode, planning, options, result.hand, true);
    const auto& st = result.run.stats;
    const PlannerResult& planned = result.run.planner;
    double updates_ms = 0.0;
    for (const double ms : planned.step_time_ms) updates_ms += ms;
    result.latency.planning_ms = result.run.setup_ms + st.time_to_final_grasp_ms;
    result.latency.reconstruction_ms = st.reconstruction_end_ms;
    result.latency.planner_initialize_ms = planned.total_time_ms - updates_ms;
    result.latency.planner_final_update_ms = planned.step_time_ms.empty() ? 0.0 : planned.step_time_ms.back();
    log(ToString(options.mode) + ": " + std::to_string(st.reconstruction_iterations) + " iterations, planner saw " +
        std::to_string(st.planner_updates) + "/" + std::to_string(st.snapshots_published) +
        " snapshots, final grasp after " + Ms(st.time_to_final_grasp_ms) + "; planner: " + result.run.planner.message);
  });
  if (result.ground_truth && !result.run.planner.grasp.contacts.empty() && result.run.planner.torque_scale > 0.0) {
    stage("grasp_on_ground_truth", [&] {
      const MeshTrueSurface truth(*result.ground_truth, options.object.empty() ? result.dataset.GroundTruthMeshPath().string()
                                                                              : "the rendered object (" + options.object + ")");
      result.grasp_truth = ScorePlanOnMesh(result.run.planner, truth, result.hand, options.planner, options.trajectories,
                                           options.grasp_truth);
      std::ostringstream line;
      line.setf(std::ios::fixed);
      line.precision(2);
      line << "grasp on the ground truth: largest contact gap " << 1e3 * result.grasp_truth->max_gap << " mm, "
           << result.grasp_truth->contacts_on_air << " on air, epsilon " << result.grasp_truth->wrench.epsilon_l1
           << (result.grasp_truth->wrench.force_closure ? ", force closure" : ", no force closure");
      log(line.str());
    });
  }
  if (result.ground_truth && run_has_fixed_points(result.run)) {
    stage("accuracy", [&] {
      result.accuracy = MeasureAccuracy(*result.run.stats.final_snapshot, *result.ground_truth,
                                        options.object.empty() ? result.dataset.GroundTruthMeshPath().string()
                                                               : "the rendered object (" + options.object + ")",
                                        options);
      const DistanceStats& d = result.accuracy->comparison.result_to_truth;
      const DistanceStats& c = result.accuracy->comparison.truth_to_result;
      std::ostringstream line;
      line.setf(std::ios::fixed);
      line.precision(2);
      line << "accuracy against the ground truth: surface -> truth mean " << 1e3 * d.mean << " mm, max " << 1e3 * d.max
           << " mm; truth -> surface mean " << 1e3 * c.mean << " mm";
      log(line.str());
    });
  }
  if (options.compare_modes) {
    const ExecutionMode other =
        options.mode == ExecutionMode::kThreaded ? ExecutionMode::kLockStep : ExecutionMode::kThreaded;
    stage("compare_" + ToString(other), [&] {
      result.other_run = RunPlanning(other, planning, options, result.hand, false);
      log(ToString(other) + ": final grasp after " + Ms(result.other_run->stats.time_to_final_grasp_ms));
    });
  }

  // ---- Outputs ----
  if (write) {
    stage("outputs", [&] { WriteRunOutputs(result, options, work.path()); });
    if (options.figures) stage("figures", [&] { WriteRunFigures(&result, options, work.path()); });
  }
  result.total_ms = total.ElapsedMs();
  result.summary = RunSummaryJson(result, options);
  result.summary["latency_ms"] = result.latency.total_ms();
  result.summary["latency"] = result.latency.ToJson();
  log("latency, images in memory -> final grasp: " + Ms(result.latency.total_ms()) + " (silhouettes " +
      Ms(result.latency.silhouettes_ms) + ", set-up " + Ms(result.latency.setup_ms) + ", compression || planning " +
      Ms(result.latency.planning_ms) + ")");
  result.summary["center_method"] = result.center_method;
  result.summary["center_message"] = result.center_message;
  result.summary["consistency"] = result.consistency ? result.consistency->ToJson() : Json(nullptr);
  if (write) {
    WriteRunReport(result, options, work.path());
    WriteJsonFile(work.path() / "summary.json", result.summary);
  }
  return result;
}

}  // namespace fvg
