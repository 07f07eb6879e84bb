// fvg-plan: the local grasp planner (stages 7-9) on a reconstructed surface.
// Reads surface.ply (points with grid_index/grid_resolution from fvg-reconstruct; any point
// cloud PLY otherwise), replays the sphere compression toward it (the planner runs on every
// snapshot, as in the method), and writes grasp.json, trajectories.json, polyline PLYs and
// summary.json into --out. With a ground-truth mesh (--ground-truth, or the dataset named by
// the summary.json beside the surface) the grasp is also scored on the object.
#include <Eigen/Eigenvalues>
#include <cmath>
#include <optional>
#include <sstream>

#include "fvg/app/app.h"
#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/core/json.h"
#include "fvg/core/limits.h"
#include "fvg/core/progress.h"
#include "fvg/eval/grasp_truth.h"
#include "fvg/grasp/grasp_json.h"
#include "fvg/grasp/plan_surface.h"
#include "fvg/grasp/synthetic.h"
#include "fvg/hand/hand.h"
#include "fvg/io/dataset.h"
#include "fvg/io/mesh_io.h"
#include "fvg/recon/surface_io.h"

namespace {

namespace fs = std::filesystem;

// The planner needs a surface around its centre: at least 4 points that span all three
// dimensions (3 points, or points on a line or a plane, have no inside and no outward normals).
void RequireSolidSpread(const std::vector<Eigen::Vector3d>& points, const std::string& file) {
  fvg::Require(points.size() >= 4, file + ": " + std::to_string(points.size()) +
                                       " points; a surface to grasp needs at least 4 that are not coplanar");
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& p : points) scatter += (p - mean) * (p - mean).transpose();
  const Eigen::Vector3d spread = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvalues();  // ascending
  fvg::Require(spread[2] > 0 && spread[0] > 1e-12 * spread[2],
               file + ": the points are " + std::string(spread[1] <= 1e-12 * spread[2] ? "collinear" : "coplanar") +
                   "; a surface to grasp must enclose a volume around its centre");
}

struct Args {
  std::string surface, out, hand, ground_truth;
  std::vector<double> center;  // x,y,z; empty: from summary.json beside the surface
  std::string objective = fvg::ToString(fvg::LocalPlannerOptions{}.objective);
  bool objective_given = false;
  double table_clearance = fvg::kDefaultTableClearance;
  bool paper = false;
  bool use_ground_truth = true;
  // Plain flags (a negated CLI11 flag does not read back from config.toml).
  bool no_ground_truth = false, no_link_collisions = false, no_global_search = false, no_restart = false,
       no_rechoose_palm = false;
  fvg::SurfacePlanOptions plan;
  fvg::GroundTruthOptions truth;
};

std::optional<fvg::Json> SummaryBeside(const Args& a) {
  const fs::path summary = fs::path(a.surface).parent_path() / "summary.json";
  if (!fs::exists(summary)) return std::nullopt;
  return fvg::ReadJsonFile(summary);
}

// The reconstruction centre: --center, else "center" of summary.json beside the surface, else none.
bool FindCenter(const Args& a, Eigen::Vector3d* center) {
  if (!a.center.empty()) {
    *center = Eigen::Vector3d(a.center[0], a.center[1], a.center[2]);
    if (!center->allFinite() || center->cwiseAbs().maxCoeff() > fvg::kMaxCoordinate)
      throw fvg::UsageError("--center: expected three finite numbers x,y,z within the largest coordinate fvg accepts");
    return true;
  }
  const auto json = SummaryBeside(a);
  if (json && json->contains("center") && (*json)["center"].is_array() && (*json)["center"].size() == 3) {
    const std::string summary = (fs::path(a.surface).parent_path() / "summary.json").string();
    for (int i = 0; i < 3; ++i) {
      fvg::Require((*json)["center"][i].is_number(), summary + ": \"center\" must hold three numbers");
      (*center)[i] = (*json)["center"][i].get<double>();
    }
    fvg::Require(center->allFinite() && center->cwiseAbs().maxCoeff() <= fvg::kMaxCoordinate,
                 summary + ": \"center\" is not finite or beyond the largest coordinate fvg accepts");
    return true;
  }
  return false;
}

// The ground-truth mesh: --ground-truth, else the dataset's (summary.json beside the surface
// names the dataset fvg-reconstruct read). Empty when there is none.
fs::path FindGroundTruth(const Args& a, std::string* how) {
  if (!a.use_ground_truth) return {};
  if (!a.ground_truth.empty()) {
    *how = "--ground-truth";
    return a.ground_truth;
  }
  const auto json = SummaryBeside(a);
  if (!json || !json->contains("dataset") || !(*json)["dataset"].is_string()) return {};
  const fs::path dataset_dir = (*json)["dataset"].get<std::string>();
  if (!fs::exists(dataset_dir / "dataset.json")) return {};
  const fvg::Dataset dataset = fvg::ReadDataset(dataset_dir);
  const fs::path mesh = dataset.GroundTruthMeshPath();
  if (mesh.empty() || !fs::exists(mesh)) return {};
  *how = "the dataset's ground truth (" + dataset_dir.string() + ")";
  return mesh;
}

std::shared_ptr<fvg::SurfaceSnapshot> ReadSurface(const Args& a, std::string* how) {
  Eigen::Vector3d center;
  const bool have_center = FindCenter(a, &center);
  Eigen::Vector3d* center_ptr = have_center ? &center : nullptr;
  const fvg::PointCloud cloud = fvg::ReadPointCloudPly(a.surface);
  RequireSolidSpread(cloud.points, a.surface);
  if (cloud.int_properties.count("grid_index") && cloud.int_properties.count("grid_resolution")) {
    *how = "cube-sphere grid from grid_index / grid_resolution";
    return fvg::ReadSurfacePly(a.surface, center_ptr);
  }
  // Any other point cloud: 8 nearest neighbours as the ring.
  auto snapshot = std::make_shared<fvg::SurfaceSnapshot>();
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  if (have_center) {
    c = center;
  } else {
    for (const auto& p : cloud.points) c += p;
    c /= static_cast<double>(cloud.size());
  }
  snapshot->center = c;
  snapshot->final = true;
  snapshot->positions = cloud.points;
  snapshot->states.assign(cloud.size(), fvg::PointState::kFixed);
  snapshot->topology = fvg::MakeKnnTopology(cloud.points, c);
  *how = "no grid_index: rings of the 8 nearest points";
  return snapshot;
}

void Run(Args& a) {
  fvg::Stopwatch total;
  fvg::LocalPlannerOptions& planner = a.plan.planner;
  fvg::ParseOptionValues([&] {
    if (a.no_ground_truth) a.use_ground_truth = false;
    if (a.no_link_collisions) planner.check_link_collisions = false;
    if (a.no_global_search) a.plan.global_search = false;
    if (a.no_restart) a.plan.restart_from_global = false;
    if (a.no_rechoose_palm) a.plan.rechoose_palm = false;
    if (a.paper) planner.ApplyPaperRule();
    if (a.objective_given || !a.paper) planner.objective = fvg::ParsePlannerObjective(a.objective);
    planner.min_contact_height = a.table_clearance;  // the table is z = 0 (stage 1)
    std::string why;
    fvg::Require(a.plan.Check(&why), why);
    fvg::Require(a.truth.Check(&why), why);
  });
  const fvg::HandModel hand = a.hand.empty() ? fvg::MakeTriFingerHand() : fvg::ReadHandModel(a.hand);

  std::string how, truth_how;
  const auto surface = ReadSurface(a, &how);
  const fs::path truth_path = FindGroundTruth(a, &truth_how);
  std::optional<fvg::MeshTrueSurface> truth;
  if (!truth_path.empty()) truth.emplace(fvg::ReadMesh(truth_path), truth_path.string());
  const double snapshot_points =
      static_cast<double>(std::max(a.plan.replay_steps, 1) + 1) * surface->positions.size();
  fvg::RequireOption(fvg::limits::kSnapshotPoints.Allows(snapshot_points),
                     "--replay-steps " + std::to_string(a.plan.replay_steps) + " on " +
                         std::to_string(surface->positions.size()) +
                         " points: " + fvg::limits::kSnapshotPoints.Message(snapshot_points));
  const fs::path out = fvg::OpenOutputFolder(a.out);  // only once the inputs have been read
  fvg::LogInfo("surface " + a.surface + ": " + std::to_string(surface->positions.size()) + " grid points (" + how +
               "); objective " + fvg::ToString(planner.objective));

  fvg::Progress progress("planning", a.plan.replay_steps + 1, true, "steps");
  if (a.plan.global_search) fvg::LogInfo("the global search on the final surface follows (--no-global-search skips it)");
  const fvg::SurfacePlan plan = fvg::PlanOnSurface(hand, *surface, a.plan, [&](int done, int) { progress.Step(done); });
  progress.Done();
  const fvg::PlannerResult& result = plan.planner;

  fvg::Json grasp = fvg::PlannerResultToJson(result, hand, planner);
  grasp["surface"] = a.surface;
  grasp["replay_steps"] = a.plan.replay_steps;
  grasp["sphere_radius"] = plan.sphere_radius;
  fvg::Json global_json = nullptr;
  if (plan.global) {
    global_json = fvg::GlobalSearchToJson(*plan.global, result.grasp, hand, planner);
    grasp["global_search"] = global_json;
  }
  if (plan.surface_palm) {
    grasp["surface_palm"] = {{"found", plan.surface_palm->found},
                             {"message", plan.surface_palm->message},
                             {"world_from_palm", fvg::ToJson(plan.surface_palm->world_from_palm)},
                             {"height_above_center", plan.surface_palm->height}};
    if (plan.surface_palm_global)
      grasp["surface_palm"]["global_search"] =
          fvg::GlobalSearchToJson(*plan.surface_palm_global, result.grasp, hand, planner);
  }
  fvg::Json truth_json = nullptr;
  if (truth) {
    const fvg::GroundTruthScore score = fvg::ScorePlanOnMesh(result, *truth, hand, planner, a.plan.trajectory, a.truth);
    truth_json = fvg::GroundTruthToJson(score);
    grasp["ground_truth"] = truth_json;
    fvg::LogInfo("on the ground truth (" + truth_how + "): largest contact gap " + std::to_string(1e3 * score.max_gap) +
                 " mm, " + std::to_string(score.contacts_on_air) + " on air, epsilon " +
                 std::to_string(score.wrench.epsilon_l1) + (score.wrench.force_closure ? ", force closure" : ", no force closure"));
  }
  fvg::WriteJsonFile(out / "grasp.json", grasp);
  fvg::WriteTrajectories(out, plan.trajectories, a.plan.trajectory);

  fvg::PointCloud contacts;
  for (const auto& c : result.grasp.contacts) {
    contacts.points.push_back(c.position);
    contacts.normals.push_back(c.normal);
  }
  fvg::WritePointCloudPly(out / "contacts.ply", contacts);

  fvg::Json summary = fvg::GraspSummaryJson(result, planner);
  summary["message"] = result.message;
  summary["surface"] = a.surface;
  summary["hand"] = hand.name;
  summary["fingers"] = hand.finger_count();
  summary["snapshots"] = result.snapshots;
  summary["moves"] = result.moves;
  summary["discarded"] = fvg::DiscardCountsToJson(result.discarded);
  summary["planning_time_ms"] = result.total_time_ms;
  summary["step_time_ms_max"] =
      result.step_time_ms.empty() ? 0.0 : *std::max_element(result.step_time_ms.begin(), result.step_time_ms.end());
  summary["time_ms"] = total.ElapsedMs();
  if (!global_json.is_null()) summary["global_search"] = global_json["summary"];
  if (!truth_json.is_null())
    summary["ground_truth"] = {{"max_gap_mm", truth_json["max_gap_mm"]},
                               {"contacts_on_air", truth_json["contacts_on_air"]},
                               {"epsilon_l1", truth_json["epsilon_l1"]},
                               {"force_closure", truth_json["force_closure"]},
                               {"holds", truth_json["holds"]},
                               {"model", truth_json["model"]},
                               {"nearest_point_force_closure", truth_json["nearest_point"]["force_closure"]}};
  fvg::WriteSummary(out, "fvg-plan", summary);
  fvg::LogInfo(std::string("status ") + fvg::ToString(result.status) + ", grasp from " + fvg::ToString(result.source) + ": CEI " +
               std::to_string(result.grasp.geometry.cei_deg) + " deg, EEGI " +
               std::to_string(result.grasp.geometry.eegi_deg) + " deg, epsilon " +
               std::to_string(result.grasp.wrench.epsilon_l1) + (result.grasp.acceptable ? "" : " (" + result.message + ")"));
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  return fvg::RunApp(
      "fvg-plan", "Plan a precision grasp on a reconstructed surface (local planner, paper Section IV)", argc, argv,
      [&](CLI::App& app) {
        fvg::LocalPlannerOptions& p = a.plan.planner;
        app.add_option("--surface", a.surface, "surface.ply from fvg-reconstruct (or any point cloud PLY)")->required();
        app.add_option("--out", a.out, "output folder")->required();
        app.add_option("--hand", a.hand, "hand description JSON (default: the built-in TriFinger-like hand, datasets/hands/trifinger.json)");
        app.add_option("--center", a.center,
                       "reconstruction centre x,y,z (m; default: summary.json beside the surface, else the mean point)")
            ->delimiter(',')->expected(3);
        app.add_option("--ground-truth", a.ground_truth,
                       "object mesh to score the grasp on (default: the dataset's, named by summary.json beside the surface)");
        app.add_flag("--no-ground-truth", a.no_ground_truth, "do not score the grasp on a ground-truth mesh");
        app.add_option("--on-air-gap", a.truth.on_air_gap, "ground truth: a fingertip pad that must travel farther than this beyond its planned contact to touch the object (or touches nothing) closes on air (m)")
            ->capture_default_str();
        app.add_option("--replay-steps", a.plan.replay_steps, "compression snapshots replayed from the sphere to the surface (0: sphere then surface)")
            ->check(fvg::WithinLimit(0, fvg::limits::kReplaySteps))->capture_default_str();
        app.add_option("--sphere-radius", a.plan.sphere_radius, "initial sphere radius (m; default: 1.15 x the largest surface radius)")
            ->check(CLI::PositiveNumber & CLI::Range(0.0, fvg::kMaxCoordinate));
        fvg::AddObjectiveOption(app, a.objective, fvg::PlannerObjectiveNames())
            ->each([&](const std::string&) { a.objective_given = true; });
        app.add_option("--lexicographic-margin", p.lexicographic_margin,
                       "lexicographic: the most of the deviation D = (CEI/Phi_CEI + EEGI/Phi_EEGI)/2 a prism can make up for")
            ->capture_default_str();
        app.add_flag("--paper", a.paper,
                     "the paper's rule exactly: objective paper-area, no feasibility restoration, no approach-side or link tests");
        app.add_option("--table-clearance", a.table_clearance, "contacts must be this high above the table z = 0 (m); a large negative value disables it")
            ->capture_default_str();
        fvg::AddGraspThresholdOptions(app, p.max_cei_deg, p.max_eegi_deg);
        app.add_option("--safety-distance", p.safety_distance, "minimum fingertip distance (m)")->capture_default_str();
        app.add_option("--max-finger-condition", p.max_finger_condition, "local kinematic index: finger Jacobian condition bound")
            ->capture_default_str();
        app.add_option("--max-hand-condition", p.max_hand_condition, "global kinematic index: hand Jacobian condition bound")
            ->capture_default_str();
        app.add_flag("--no-link-collisions", a.no_link_collisions, "do not test finger links against the surface and each other");
        app.add_option("--max-combinations", p.max_combinations_per_move, "refuse hands with more neighbour combinations per move (9^fingers; 0 = the FVG_MAX_GRASP_COMBINATIONS limit, 1e6)")
            ->capture_default_str();
        app.add_option("--k-neighbors", p.normals.k_neighbors, "PCL normal estimation: k nearest neighbours")->capture_default_str();
        app.add_option("--normal-radius", p.normals.radius, "PCL normal estimation: radius (m), overrides k when > 0")
            ->capture_default_str();
        fvg::AddFrictionOption(app, p.wrench.friction);
        app.add_option("--cone-edges", p.wrench.cone_edges, "edges of the friction cones")->capture_default_str();
        fvg::AddNormalMarginOption(app, p.wrench.normal_margin_deg);
        app.add_option("--torque-scale", p.wrench.torque_scale,
                       "epsilon's torque scale (m; default 0: the largest distance from the centre to the surface)")
            ->capture_default_str();
        app.add_option("--ik-gain", p.ik.gain, "CLIK gain")->capture_default_str();
        app.add_option("--ik-iterations", p.ik.max_iterations, "CLIK iterations")->capture_default_str();
        app.add_option("--ik-tolerance", p.ik.tolerance, "CLIK tolerance (m)")->capture_default_str();
        app.add_option("--floating-distance", a.plan.trajectory.floating_distance, "delta_f (m)")->capture_default_str();
        app.add_option("--trajectory-smoothing", a.plan.trajectory.smoothing_half_window,
                       "trajectory low-pass filter half window (via points)")
            ->capture_default_str();
        app.add_option("--global-normal-tolerance", a.plan.global.normal_tolerance_deg, "global search pruning: normal cone (deg)")
            ->capture_default_str();
        app.add_flag("--no-global-search", a.no_global_search,
                     "skip the global search on the final surface (it still runs for a restart)");
        app.add_flag("--no-restart", a.no_restart,
                     "report the local grasp even when it fails on the final surface (default: restart the planner "
                     "there from the global search's best grasp)");
        app.add_flag("--no-rechoose-palm", a.no_rechoose_palm,
                     "restart only with the palm kept from the sphere (default: when nothing holds with it, also "
                     "try a palm chosen for the final surface)");
      },
      [&] { Run(a); });
}
