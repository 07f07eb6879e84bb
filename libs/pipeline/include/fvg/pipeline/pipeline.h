#pragma once
// The whole method end to end (what fvg-run does):
//   simulation  (--object): scene -> detection and centring -> stations -> render dataset
//   real data   (--dataset): read the dataset folder
//   then: silhouettes -> (pose refinement) -> centre and bounding sphere ->
//         reconstruction || planning (two threads, fvg/pipeline/concurrent.h) -> trajectories
//   -> outputs (surface.ply, grasp.json, trajectories.json, figures/*.png, report.html,
//      summary.json with the wall time of the run and of every stage).
#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fvg/calib/pose_refinement.h"
#include "fvg/core/camera.h"
#include "fvg/core/json.h"
#include "fvg/core/surface.h"
#include "fvg/eval/metrics.h"
#include "fvg/grasp/ground_truth.h"
#include "fvg/grasp/planner.h"
#include "fvg/grasp/trajectory.h"
#include "fvg/hand/hand.h"
#include "fvg/io/dataset.h"
#include "fvg/io/mesh_io.h"
#include "fvg/methods/reconstructor.h"
#include "fvg/pipeline/centering.h"
#include "fvg/pipeline/concurrent.h"
#include "fvg/recon/center.h"
#include "fvg/recon/dataset_silhouettes.h"
#include "fvg/recon/sphere_setup.h"
#include "fvg/recon/visual_hull_test.h"
#include "fvg/silhouette/silhouette.h"
#include "fvg/sim/noise.h"
#include "fvg/sim/objects.h"
#include "fvg/sim/renderer.h"
#include "fvg/sim/stations.h"

namespace fvg {

// Where the silhouettes come from.
enum class MaskSource {
  kAuto,     // given masks when every view has one, else blob analysis of the images
  kExtract,  // blob analysis of the images (SilhouetteOptions)
  kGiven,    // the dataset's masks (error when a view has none)
};
MaskSource ParseMaskSource(const std::string& text);  // "auto" | "extract" | "given"
std::string ToString(MaskSource source);

struct PipelineOptions {
  // Input: exactly one of `object` (built-in name or mesh file) and `dataset` (folder).
  std::string object;
  std::filesystem::path dataset;
  // Output folder; empty runs in memory only (tests), writing nothing.
  std::filesystem::path out_dir;

  // ---- Simulation (--object) ----
  ObjectOptions object_options;
  CameraIntrinsics intrinsics;          // default: 640 x 480, f = 800 (set in the constructor)
  StationOptions stations;              // paper defaults (n1 = 4, alpha1 = 45, n2 = 8, alpha2 = 80)
  double noise_sigma = 0.0;             // image noise (grey levels)
  PoseErrorOptions pose_error;          // robot pose error written into the dataset
  std::uint64_t seed = 1;
  // Initial camera for detection: looking straight down from `initial_height` above the table,
  // displaced by `initial_offset_xy` from the object's xy centre (the object somewhere in view).
  double initial_height = 0.45;
  Eigen::Vector2d initial_offset_xy = Eigen::Vector2d(0.05, -0.04);
  CenteringOptions centering;
  bool centering_enabled = true;        // false: stations around the mesh's bounding-box centre

  // ---- Silhouettes ----
  MaskSource mask_source = MaskSource::kExtract;  // --object default: the method's blob analysis
  SilhouetteOptions silhouette;                   // --object: fixed threshold 0.19 * 255 (the rendered scene)
  // --dataset: the photo defaults of fvg-silhouettes (automatic threshold, relative cleaning,
  // holes across views, consistency check), so that fvg-run and fvg-silhouettes agree.
  SilhouetteOptions dataset_silhouette;
  SuspectAction suspect_views = SuspectAction::kKeep;  // --dataset: suspect views kept, dropped or repaired

  // ---- Pose refinement (Ceres) ----
  bool refine_poses = false;
  PoseRefinementOptions refinement;

  // ---- Reconstruction ----
  // The object rests on the table z = 0: nothing below it is object. Cameras all look from above,
  // so without this the visual hull extends below the table (the cones go on through it) and the
  // sphere's lower half is fixed under the table. Implemented as the visual hull's support plane
  // (VisualHullTestOptions::support_plane). auto (default): z = 0 for --object; for --dataset
  // the table the dataset states (fvg-render's scene.table; DatasetSupportPlane), none otherwise
  // (a real dataset's world frame need not have its table at z = 0). on: that, else z = 0.
  TablePlaneChoice table_plane = TablePlaneChoice::kAuto;
  VisualHullTestOptions hull;
  BoundingSphereOptions bounding;
  CenterChoice center = CenterChoice::kDeepest;  // compression centre (fvg/recon/sphere_setup.h)
  // The reconstruction method, from the registry (fvg/methods/reconstructor.h): one that grows its
  // surface step by step (progressive: sphere, the default, or sphere-paper), since the planner
  // follows that surface while it grows. Its options by their registry names, as fvg-reconstruct's
  // flags ({"ns": 6144, "max-centers": 8}); options not given keep the method's defaults.
  std::string method = kDefaultReconstructor;
  Json method_options = Json::object();

  // ---- Planner ----
  std::filesystem::path hand_file;       // empty: the default three-finger hand
  LocalPlannerOptions planner;
  // Fingertips cannot reach the part of the object that rests on the table: with the table plane
  // on, the planner's min_contact_height is raised to this (m).
  double table_clearance = kDefaultTableClearance;
  GroundTruthOptions grasp_truth;       // scoring the grasp on the ground-truth mesh, when there is one
  TrajectoryOptions trajectories;       // δf, low-pass filter, final approach

  // ---- Accuracy (when the true mesh is known: --object, or a dataset naming its mesh) ----
  SurfaceComparisonOptions accuracy;    // samples of the true surface, seed
  std::vector<double> accuracy_tau_m{0.001, 0.002, 0.005};  // F-score distances (as fvg-eval's)

  // ---- Concurrency ----
  ExecutionMode mode = ExecutionMode::kThreaded;
  // Also run the other mode on the same input (fresh reconstruction and planner) and report the
  // difference in time to the final grasp and in the final indices.
  bool compare_modes = false;

  // ---- Outputs ----
  bool figures = true;
  int figure_width = 960;
  int figure_height = 720;
  bool progress = true;
  // Receives one line per stage ("[fvg-run] ..." on the console in the app); may be empty.
  std::function<void(const std::string&)> log;

  PipelineOptions();
  bool Check(std::string* why = nullptr) const;
};

// The reconstruction against the ground-truth mesh, by libs/eval's measures (ComparePoints,
// FScore): the fixed surface points to the true surface (accuracy; one-sided for a visual hull,
// which contains the object: it bulges where no view carves) and area samples of the true
// surface to the nearest fixed point (completeness).
struct ReconstructionAccuracy {
  std::string truth;       // which mesh
  std::size_t points = 0;  // fixed surface points compared
  SurfaceComparison comparison;
  struct AtDistance {
    double tau_m = 0.0;
    double precision = 0.0;  // fraction of surface points within tau of the truth
    double recall = 0.0;     // fraction of the true surface within tau of a surface point
    double fscore = 0.0;
  };
  std::vector<AtDistance> at_distance;  // one per PipelineOptions::accuracy_tau_m
  Json ToJson() const;                  // distances in mm (summary.json "accuracy")
};

struct StageTiming {
  std::string stage;
  double ms = 0.0;
};

// One run of reconstruction || planning.
struct PlanningRun {
  ExecutionMode mode = ExecutionMode::kThreaded;
  double setup_ms = 0.0;  // building the compression and the planner, before the two threads start
  ConcurrentStats stats;
  PlannerResult planner;
  // The method's result (ProgressiveReconstruction::Finish): status, message, the fixed points
  // and the method's own summary in `details` (sphere methods: points fixed and lost, centres).
  ReconstructionResult reconstruction;
  std::size_t points_lost() const;   // details' points_lost (0 for methods that lose none)
  std::size_t sphere_points() const;  // the sphere's rays (details' main_rays), else the final surface's points
  std::vector<FingerTrajectory> trajectories;               // per finger (fvg/grasp/trajectory.h)
  std::vector<std::vector<Eigen::Vector3d>> finger_paths;   // each trajectory's Path(), for figures
  Json ToJson() const;  // mode, timing, status, indices, the reconstruction
};

// The latency a robot waits for, images in memory -> final grasp (summary.json "latency_ms" and
// "latency"): the parts of the path on its critical route, without file reading and writing,
// figures or accuracy measures. The stages follow one another, so latency_ms is their sum:
//   silhouettes_ms   the views' silhouettes (blob analysis, or the given masks analysed); for
//                    --dataset the photo path of fvg-silhouettes, reading the files included
//   setup_ms         hull test, centre and verified bounding sphere (SphereSetup::time_ms)
//   planning_ms      building the compression and the planner, then start -> the planner done
//                    with the final surface (the two threads; ConcurrentStats)
// and, inside planning_ms: reconstruction_ms (start -> final snapshot published),
// planner_initialize_ms (the initial grasp on the sphere, concurrent with the compression),
// planner_final_update_ms (the climb on the final surface, after it).
struct LatencyBreakdown {
  double silhouettes_ms = 0.0;
  bool silhouettes_include_reading = false;
  double setup_ms = 0.0;
  double planning_ms = 0.0;
  double reconstruction_ms = 0.0;
  double planner_initialize_ms = 0.0;
  double planner_final_update_ms = 0.0;
  double total_ms() const { return silhouettes_ms + setup_ms + planning_ms; }
  Json ToJson() const;
};

struct PipelineResult {
  std::string input;                         // object name / mesh / dataset folder
  Dataset dataset;                           // as used (given poses; refined when refined)
  std::vector<Camera> cameras;               // cameras used for reconstruction
  std::vector<Silhouette> silhouettes;       // one per view
  std::optional<CenteringResult> centering;  // simulation only
  std::optional<PoseRefinementSummary> refinement;
  std::optional<TriangleMesh> ground_truth;  // simulation, or the dataset's mesh when given
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double center_rms_ray_distance = 0.0;
  std::string center_method;                 // "deepest point" | "centroid rays"
  std::string center_message;
  BoundingSphere sphere;
  std::optional<SilhouetteConsistency> consistency;  // --dataset
  bool table_plane = false;                  // a table plane bounded the visual hull
  HandModel hand;
  PlanningRun run;                           // the selected mode
  std::optional<GroundTruthScore> grasp_truth;  // run's grasp on the ground-truth mesh (when there is one)
  std::optional<ReconstructionAccuracy> accuracy;  // the final surface against it (when there is one)
  std::optional<PlanningRun> other_run;      // compare_modes: the other mode
  std::vector<StageTiming> stages;
  double total_ms = 0.0;
  LatencyBreakdown latency;                  // images in memory -> final grasp
  std::vector<std::string> figures;          // relative paths written under out_dir
  Json summary;                              // what summary.json holds
};


// Runs everything; throws fvg::Error with a one-line reason (naming the file or stage) on
// failure. Writes into options.out_dir unless it is empty.
PipelineResult RunPipeline(const PipelineOptions& options);

}  // namespace fvg
