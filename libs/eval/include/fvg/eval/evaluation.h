#pragma once
// Runs reconstruction methods on datasets in-process and measures them (stage 6 and
// "Accuracy is measured, not assumed"): the engine of fvg-eval.
#include <Eigen/Core>
#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "fvg/core/camera.h"
#include "fvg/core/json.h"
#include "fvg/eval/metrics.h"
#include "fvg/grasp/ground_truth.h"
#include "fvg/grasp/plan_surface.h"
#include "fvg/io/dataset.h"
#include "fvg/io/mesh_io.h"
#include "fvg/recon/sphere_setup.h"
#include "fvg/methods/reconstructor.h"
#include "fvg/recon/visual_hull_test.h"

namespace fvg {

struct EvalOptions {
  // Registered reconstruction methods (fvg/methods/reconstructor.h), run in this order.
  std::vector<std::string> methods{"sphere", "sphere-paper", "exact-hull", "voxel"};
  // Their options, by option name ({"ns": 1500, "voxel-resolution": 64}; the others keep the
  // methods' defaults): Reconstructor::Configure.
  Json method_options = Json::object();
  int folds = 3;                  // k-fold silhouette IoU over the views (0 = off)
  bool kfold_slow = false;        // also for slow methods (exact-hull: k more hulls)
  OutsideImagePolicy outside_image = OutsideImagePolicy::kIgnoreView;  // as fvg-reconstruct
  TablePlaneChoice table_plane = TablePlaneChoice::kAuto;              // as fvg-reconstruct
  bool use_true_poses = false;    // reconstruct with cam_from_world_true when present
  SurfaceComparisonOptions compare;
  // Sphere methods: plan a grasp on the result (as fvg-plan does, default hand) and, with a
  // ground-truth mesh, score it on the object (grasp_* columns, fvg/grasp/ground_truth.h).
  bool grasp = true;
  SurfacePlanOptions grasp_plan = DefaultGraspPlan();
  GroundTruthOptions grasp_truth;
  static SurfacePlanOptions DefaultGraspPlan();  // fvg-plan's defaults, without the global search
  // F-score distances (m): one metric fscore_<tau in mm>mm each (FScoreKey), with a truth.
  std::vector<double> fscore_tau_m{0.001, 0.002, 0.005};
  bool Check(std::string* why = nullptr) const;
};

// "fscore_2mm" for tau = 0.002 m (the metric's key in metrics.csv / metrics.json).
std::string FScoreKey(double tau_m);

// What every method needs from a dataset, computed once.
struct EvalInputs {
  std::string name;
  Dataset dataset;
  std::vector<Camera> cameras;
  std::vector<cv::Mat> masks;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // the compression's start sphere (SphereSetup::sphere)
  double radius = 0.0;
  // A sphere holding the hull (SphereSetup::region): the cube of the exact hull and voxel
  // carving; also every method's bounding ball when the set-up made it one.
  Eigen::Vector3d region_center = Eigen::Vector3d::Zero();
  double region_radius = 0.0;
  std::optional<VisualHullTestOptions::Ball> bounding_ball;
  std::optional<Eigen::Vector4d> support_plane;  // the table that bounds every method's hull
  std::string sphere_note;  // how the bounding sphere was obtained
  bool has_truth = false;
  TriangleMesh truth;
};
// Reads the dataset, its masks (every view must have one: run fvg-silhouettes first), the
// ground-truth mesh when present, and the centre and bounding sphere as fvg-reconstruct prepares
// them (PrepareSphereSetup: the deepest point of the hull, the verified sphere or the dataset's
// own, e.g. source.unit_sphere_world written by fvg-import for DTU).
EvalInputs LoadEvalInputs(const std::filesystem::path& dataset_dir, const EvalOptions& options);

// One reconstruction (a method's result, or another tool's read by LoadExternalResult).
using Reconstruction = ReconstructionResult;
// Runs `method` on the views listed in `views` (all when empty) with the inputs' sphere.
Reconstruction RunMethod(const Reconstructor& method, const EvalInputs& inputs, const std::vector<std::size_t>& views,
                         const EvalOptions& options);

struct MethodEvaluation {
  std::string dataset, method;
  Reconstruction result;
  Json metrics = Json::object();         // flat: time_ms, memory, distances, IoU, ...
  std::vector<double> distances;         // result -> truth (plots): area-uniform samples of the result
  std::vector<double> vertex_errors;     // with a truth: distance (m) of each result vertex
                                         // (mesh vertices, or the points) to the truth surface
};

// A result made by another tool (`--result NAME=PATH`): a triangle mesh, or a point cloud (PLY
// without faces; normals when present). Throws fvg::Error naming the file.
Reconstruction LoadExternalResult(const std::string& name, const std::filesystem::path& path);
// Measures a given result on the dataset as EvaluateDataset measures a method's, except the
// k-fold silhouette IoU (the result cannot be re-made without views); its silhouette IoU is taken
// in every view instead (sil_iou_views_mean / _min, also given for the methods).
MethodEvaluation EvaluateResult(const EvalInputs& inputs, Reconstruction result, const EvalOptions& options);

// Runs every method on the dataset and measures it; an exact visual hull's result (exact-hull),
// when present, also gives the point methods' distance to the exact hull. Progress on stderr. A method that throws gets
// a row with status "error" and the exception's message (no metrics); the others still run.
std::vector<MethodEvaluation> EvaluateDataset(const EvalInputs& inputs, const EvalOptions& options);

// Rows with status "error" and `message` for every method of `options` on `dataset` (a dataset
// that could not be loaded).
std::vector<MethodEvaluation> ErrorRows(const std::string& dataset, const EvalOptions& options,
                                        const std::string& message);

// metrics.csv, metrics.json, report.html (tables, an interactive 3D view of every dataset's
// results and truth), figures/ (PNG + SVG + CSV each) and results/ (each reconstruction as PLY,
// and with a truth its per-vertex error PLY) in `out_dir`.
void WriteEvaluationReport(const std::filesystem::path& out_dir, const std::vector<EvalInputs*>& inputs,
                           const std::vector<MethodEvaluation>& results, const std::string& command);

// Peak resident set size of this process so far (MB).
double PeakRssMb();

}  // namespace fvg
