#include "fvg/eval/evaluation.h"

#include <sys/resource.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "fvg/core/error.h"
#include "fvg/core/limits.h"
#include "fvg/core/progress.h"
#include "fvg/eval/grasp_truth.h"
#include "fvg/io/image_io.h"
#include "fvg/io/mesh_io.h"
#include "fvg/recon/center.h"
#include "fvg/recon/sphere_setup.h"

namespace fvg {

double PeakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // kB on Linux
}

SurfacePlanOptions EvalOptions::DefaultGraspPlan() {
  SurfacePlanOptions plan;
  plan.planner.min_contact_height = kDefaultTableClearance;  // as fvg-plan: the table is z = 0
  plan.global_search = false;
  return plan;
}

bool EvalOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (methods.empty()) return fail("no methods");
  try {
    CheckMethodOptionNames(method_options);
    for (const std::string& method : methods) MakeReconstructor(method, method_options);
  } catch (const Error& e) {
    return fail(e.what());
  }
  if (folds < 0 || folds == 1) return fail("folds must be 0 (off) or >= 2");
  std::string sub;
  if (grasp && !grasp_plan.Check(&sub)) return fail("grasp: " + sub);
  if (grasp && !grasp_truth.Check(&sub)) return fail(sub);
  for (const double tau : fscore_tau_m)
    if (!(tau > 0)) return fail("F-score distances must be > 0");
  return compare.Check(why);
}

EvalInputs LoadEvalInputs(const std::filesystem::path& dir, const EvalOptions& options) {
  EvalInputs in;
  in.dataset = ReadDataset(dir);
  in.name = std::filesystem::absolute(in.dataset.root).lexically_normal().filename().string();
  if (in.name.empty()) in.name = std::filesystem::absolute(in.dataset.root).lexically_normal().parent_path().filename().string();
  // The same preparation as fvg-reconstruct (fvg/recon/sphere_setup.h): masks, cameras, the
  // centre inside the hull and the verified sphere, or the dataset's own sphere when the
  // silhouettes bound none (DTU: the house leaves the frame in every view).
  SphereSetupOptions so;
  so.hull.outside_image = options.outside_image;
  so.use_true_poses = options.use_true_poses;
  so.table_plane = options.table_plane;
  const SphereSetup setup = PrepareSphereSetup(in.dataset, so);
  in.cameras = setup.cameras;
  in.masks = setup.masks;
  in.center = setup.sphere.center;
  in.radius = setup.sphere.radius;
  in.region_center = setup.region.center;
  in.region_radius = setup.region.radius;
  if (setup.region_bounds_hull) in.bounding_ball = setup.hull->options().bounding_ball;
  in.support_plane = setup.hull->options().support_plane;
  in.sphere_note = setup.sphere.message + "; centre: " + setup.center_message;
  const auto gt = in.dataset.GroundTruthMeshPath();
  if (!gt.empty() && std::filesystem::exists(gt)) {
    in.truth = ReadMesh(gt);
    in.has_truth = true;
  }
  return in;
}

Reconstruction RunMethod(const Reconstructor& method, const EvalInputs& in, const std::vector<std::size_t>& subset,
                         const EvalOptions& options) {
  ReconstructionInput input;
  if (subset.empty()) {
    input.cameras = in.cameras;
    input.masks = in.masks;
  } else {
    for (std::size_t i : subset) {
      input.cameras.push_back(in.cameras.at(i));
      input.masks.push_back(in.masks.at(i));
    }
  }
  input.hull_options.outside_image = options.outside_image;
  input.hull_options.bounding_ball = in.bounding_ball;
  input.hull_options.support_plane = in.support_plane;
  input.center = in.center;
  input.radius = in.radius;
  input.region_center = in.region_center;
  input.region_radius = in.region_radius;
  return method.Run(input);
}

namespace {
double PointRadius(const std::vector<Eigen::Vector3d>& pts) {
  Eigen::Vector3d lo = pts[0], hi = pts[0];
  for (const auto& p : pts) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::Vector3d e = hi - lo;
  const double area = 2.0 * (e.x() * e.y() + e.y() * e.z() + e.z() * e.x());
  return 0.75 * std::sqrt(area / pts.size());
}

cv::Mat RenderResultMask(const Reconstruction& r, const Camera& cam) {
  if (r.is_mesh) return RenderMeshMask(r.mesh, cam);
  return RenderPointsMask(r.points, cam, PointRadius(r.points));
}

const double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

namespace {
const char* const kMetricKeys[] = {"acc_mean", "acc_median", "acc_p95", "acc_max", "comp_mean", "comp_median",
                                   "comp_p95", "hausdorff", "chamfer", "normal_err_mean_deg", "normal_err_median_deg",
                                   "volume_iou", "sil_iou_kfold", "sil_iou_min", "dist_to_hull_mean",
                                   "dist_to_hull_p95", "dist_to_hull_max", "sil_iou_views_mean", "sil_iou_views_min",
                                   "grasp_cei_deg", "grasp_eegi_deg", "grasp_epsilon", "grasp_gt_epsilon",
                                   "grasp_gt_max_gap_mm"};

// A grasp planned on a sphere method's surface and, with a ground truth, scored on the object.
void EvaluateGrasp(const EvalInputs& in, const Reconstruction& r, const EvalOptions& options, Json* m) {
  const HandModel hand = MakeTriFingerHand();
  const SurfacePlan plan = PlanOnSurface(hand, *r.snapshot, options.grasp_plan);
  const PlannerResult& p = plan.planner;
  (*m)["grasp_status"] = ToString(p.status);
  (*m)["grasp_objective"] = ToString(options.grasp_plan.planner.objective);
  (*m)["grasp_acceptable"] = p.grasp.acceptable;
  // Which search produced the grasp: the local planner, or a restart on the final surface (with
  // the palm kept from the sphere, or with one chosen for the surface).
  (*m)["grasp_source"] = std::string(ToString(p.source)) + (p.restart && p.restart->found && p.restart->palm_rechosen
                                                                 ? " (palm chosen for the surface)" : "");
  (*m)["grasp_cei_deg"] = p.grasp.geometry.cei_deg;
  (*m)["grasp_eegi_deg"] = p.grasp.geometry.eegi_deg;
  (*m)["grasp_epsilon"] = p.grasp.wrench.epsilon_l1;
  (*m)["grasp_force_closure"] = p.grasp.wrench.force_closure;
  (*m)["grasp_planning_ms"] = p.total_time_ms;
  if (!in.has_truth || p.grasp.contacts.empty() || !(p.torque_scale > 0.0)) return;
  const MeshTrueSurface truth(in.truth, in.dataset.GroundTruthMeshPath().string());
  const GroundTruthScore score = ScorePlanOnMesh(p, truth, hand, options.grasp_plan.planner, options.grasp_plan.trajectory,
                                                  options.grasp_truth);
  (*m)["grasp_gt_epsilon"] = score.wrench.epsilon_l1;
  (*m)["grasp_gt_force_closure"] = score.wrench.force_closure;
  (*m)["grasp_gt_max_gap_mm"] = 1e3 * score.max_gap;
  (*m)["grasp_gt_on_air"] = score.contacts_on_air;
  (*m)["grasp_gt_holds"] = score.Holds();
}
}  // namespace

std::vector<MethodEvaluation> ErrorRows(const std::string& dataset, const EvalOptions& options,
                                        const std::string& message) {
  std::vector<MethodEvaluation> rows;
  for (const std::string& method : options.methods) {
    MethodEvaluation ev;
    ev.dataset = dataset;
    ev.method = method;
    ev.result.method = method;
    ev.result.status = ReconstructionStatus::kError;
    ev.result.message = message;
    Json& m = ev.metrics;
    m["dataset"] = dataset;
    m["method"] = method;
    m["status"] = "error";
    m["message"] = message;
    m["time_ms"] = kNaN;
    m["volume"] = kNaN;
    for (const char* key : kMetricKeys) m[key] = kNaN;
    for (const double tau : options.fscore_tau_m) m[FScoreKey(tau)] = kNaN;
    rows.push_back(std::move(ev));
  }
  return rows;
}

namespace {
// Every measure of one result except the k-fold silhouette IoU (which re-runs the method).
void Measure(const EvalInputs& in, const EvalOptions& options, MethodEvaluation& ev) {
  {
    const std::string& method = ev.method;
    const Reconstruction& r = ev.result;
    Json& m = ev.metrics;
    m["dataset"] = in.name;
    m["method"] = method;
    m["status"] = ToString(r.status);
    m["message"] = r.message;
    m["views"] = in.cameras.size();
    m["sphere"] = in.sphere_note;
    m["time_ms"] = r.time_ms;
    m["peak_rss_mb"] = PeakRssMb();
    m["points"] = r.is_mesh ? r.mesh.vertices.size() : r.points.size();
    m["faces"] = r.mesh.faces.size();
    // Sphere methods carry their grid mesh beside the points (Reconstruction::mesh).
    const bool closed = !r.mesh.faces.empty() && r.mesh.IsClosed();
    m["closed"] = closed;
    m["volume"] = closed ? r.mesh.SignedVolume() : kNaN;
    for (const char* key : kMetricKeys) m[key] = kNaN;
    for (const double tau : options.fscore_tau_m) m[FScoreKey(tau)] = kNaN;
    if (in.has_truth && !r.empty()) {
      const SurfaceComparison c = r.is_mesh ? CompareMeshes(r.mesh, in.truth, options.compare)
                                            : ComparePoints(r.points, r.normals, in.truth, options.compare);
      m["acc_mean"] = c.result_to_truth.mean;
      m["acc_median"] = c.result_to_truth.median;
      m["acc_p95"] = c.result_to_truth.p95;
      m["acc_max"] = c.result_to_truth.max;
      m["comp_mean"] = c.truth_to_result.mean;
      m["comp_median"] = c.truth_to_result.median;
      m["comp_p95"] = c.truth_to_result.p95;
      m["hausdorff"] = c.hausdorff;
      m["chamfer"] = c.chamfer;
      if (!r.is_mesh && r.normals.empty()) {
      } else {
        m["normal_err_mean_deg"] = c.normal_error_mean_deg;
        m["normal_err_median_deg"] = c.normal_error_median_deg;
      }
      if (c.has_volume_iou) m["volume_iou"] = c.volume_iou;
      // Each result vertex's distance to the truth (the per-vertex error PLY and the 3D view).
      const MeshDistance to_truth(in.truth);
      const auto& vertices = r.is_mesh ? r.mesh.vertices : r.points;
      ev.vertex_errors.reserve(vertices.size());
      for (const auto& v : vertices) ev.vertex_errors.push_back(to_truth.Distance(v));
      if (!r.is_mesh && closed && in.truth.IsClosed())
        m["volume_iou"] = VolumeIoU(r.mesh, in.truth, options.compare.iou_samples, options.compare.seed + 2);
      for (const double tau : options.fscore_tau_m)
        m[FScoreKey(tau)] = FScore(c.result_to_truth_distances, c.truth_to_result_distances, tau);
      ev.distances = c.result_to_truth_distances;
    }
    // Silhouette IoU in every view the result was made from (re-projection; about 1 for a hull).
    if (!r.empty() && !in.cameras.empty()) {
      double sum = 0.0, worst = 1.0;
      for (std::size_t i = 0; i < in.cameras.size(); ++i) {
        const double iou = MaskIoU(RenderResultMask(r, in.cameras[i]), in.masks[i]);
        sum += iou;
        worst = std::min(worst, iou);
      }
      m["sil_iou_views_mean"] = sum / in.cameras.size();
      m["sil_iou_views_min"] = worst;
    }
    m["details"] = r.details;
  }
}

MethodEvaluation EvaluateMethod(const EvalInputs& in, const std::string& name, const EvalOptions& options) {
  {
    const std::unique_ptr<Reconstructor> method = MakeReconstructor(name, options.method_options);
    MethodEvaluation ev;
    ev.dataset = in.name;
    ev.method = name;
    ev.result = RunMethod(*method, in, {}, options);
    Measure(in, options, ev);
    const Reconstruction& r = ev.result;
    Json& m = ev.metrics;
    if (options.folds >= 2 && in.cameras.size() >= 3 && !r.empty() && (!method->GetTraits().slow || options.kfold_slow)) {
      const int k = std::min<int>(options.folds, static_cast<int>(in.cameras.size()));
      double sum = 0.0, worst = 1.0;
      int count = 0;
      for (int f = 0; f < k; ++f) {
        std::vector<std::size_t> train, held;
        for (std::size_t i = 0; i < in.cameras.size(); ++i) (static_cast<int>(i % k) == f ? held : train).push_back(i);
        if (train.size() < 2 || held.empty()) continue;
        const Reconstruction rf = RunMethod(*method, in, train, options);
        for (std::size_t i : held) {
          const double iou = rf.empty() ? 0.0 : MaskIoU(RenderResultMask(rf, in.cameras[i]), in.masks[i]);
          sum += iou;
          worst = std::min(worst, iou);
          ++count;
        }
      }
      if (count > 0) {
        m["sil_iou_kfold"] = sum / count;
        m["sil_iou_min"] = worst;
        m["folds"] = k;
      }
    }
    if (options.grasp && r.snapshot && !r.empty()) {
      try {
        EvaluateGrasp(in, r, options, &m);
      } catch (const Error& e) {
        m["grasp_status"] = std::string("error: ") + e.what();
      }
    }
    return ev;
  }
}
}  // namespace

std::string FScoreKey(double tau_m) {
  std::ostringstream key;
  key << "fscore_" << 1000.0 * tau_m << "mm";
  return key.str();
}

Reconstruction LoadExternalResult(const std::string& name, const std::filesystem::path& path) {
  Require(!name.empty(), "--result: empty name for " + path.string());
  Reconstruction r;
  r.method = name;
  r.details = {{"file", path.string()}};
  const Stopwatch watch;
  const std::string ext = path.extension().string();
  bool has_faces = true;
  if (ext == ".ply" || ext == ".PLY") {
    // A PLY without faces is a point cloud (e.g. another tool's points, or a surface.ply).
    std::ifstream in(path, std::ios::binary);
    Require(static_cast<bool>(in), path.string() + ": cannot open the result");
    std::string line;
    has_faces = false;
    while (std::getline(in, line) && line.rfind("end_header", 0) != 0)
      if (line.rfind("element face ", 0) == 0 && std::stoll(line.substr(13)) > 0) has_faces = true;
  }
  if (has_faces) {
    r.is_mesh = true;
    r.mesh = ReadMesh(path);
  } else {
    const PointCloud cloud = ReadPointCloudPly(path);
    r.points = cloud.points;
    if (cloud.HasNormals()) r.normals = cloud.normals;
    Require(!r.points.empty(), path.string() + ": the result has no points");
  }
  r.message = "read in " + std::to_string(watch.ElapsedMs()) + " ms";
  r.time_ms = kNaN;  // made by another tool: its time is not known here
  return r;
}

MethodEvaluation EvaluateResult(const EvalInputs& in, Reconstruction result, const EvalOptions& options) {
  MethodEvaluation ev;
  ev.dataset = in.name;
  ev.method = result.method;
  ev.result = std::move(result);
  Measure(in, options, ev);
  ev.metrics["source"] = "external";
  return ev;
}

std::vector<MethodEvaluation> EvaluateDataset(const EvalInputs& in, const EvalOptions& options) {
  std::string why;
  Require(options.Check(&why), "evaluation options: ", why);
  std::vector<MethodEvaluation> out;
  Progress progress("eval " + in.name, options.methods.size(), true, "methods");
  std::size_t done = 0;
  for (const std::string& method : options.methods) {
    progress.Step(done, method);
    try {
      out.push_back(EvaluateMethod(in, method, options));
    } catch (const std::exception& e) {
      // One failing method does not end the run: an error row, then the next method.
      EvalOptions one = options;
      one.methods = {method};
      out.push_back(ErrorRows(in.name, one, e.what()).front());
      out.back().metrics["views"] = in.cameras.size();
    }
    progress.Step(++done, method + " " + ToString(out.back().result.status));
  }
  // Sphere points against the exact hull of the same silhouettes.
  const MethodEvaluation* exact = nullptr;
  for (const auto& ev : out)
    if (HasReconstructor(ev.method) && MakeReconstructor(ev.method)->GetTraits().exact_visual_hull &&
        ev.result.is_mesh && !ev.result.mesh.empty())
      exact = &ev;
  if (exact) {
    for (auto& ev : out) {
      if (ev.result.is_mesh || ev.result.points.empty()) continue;
      const DistanceStats d = PointsToMeshDistance(ev.result.points, exact->result.mesh);
      ev.metrics["dist_to_hull_mean"] = d.mean;
      ev.metrics["dist_to_hull_p95"] = d.p95;
      ev.metrics["dist_to_hull_max"] = d.max;
    }
  }
  progress.Done();
  return out;
}

}  // namespace fvg
