// fvg-plan: the local grasp planner (SPEC stages 7-9) on a reconstructed surface.
// Reads surface.ply (points with grid_index/grid_resolution from fvg-reconstruct; any point
// cloud PLY otherwise), replays the sphere compression toward it (the planner runs on every
// snapshot, as in the method), and writes grasp.json, trajectories.json, polyline PLYs and
// summary.json into --out.
#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>

#include "fvg/app/app.h"
#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/core/json.h"
#include "fvg/core/limits.h"
#include "fvg/core/progress.h"
#include "fvg/grasp/global_search.h"
#include "fvg/grasp/planner.h"
#include "fvg/grasp/synthetic.h"
#include "fvg/grasp/trajectory.h"
#include "fvg/hand/hand.h"
#include "fvg/io/mesh_io.h"
#include "fvg/recon/surface_io.h"

namespace {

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
  std::string surface, out, hand, center, objective = "area";
  int replay_steps = 20;
  double sphere_radius = 0.0;
  double table_clearance = 0.01;
  bool paper = false;
  bool global_search = true;
  fvg::LocalPlannerOptions planner;
  fvg::TrajectoryOptions trajectory;
  fvg::GlobalSearchOptions global;
};

Eigen::Vector3d ParseVector(const std::string& text, const std::string& what) {
  std::stringstream ss(text);
  Eigen::Vector3d v;
  char sep;
  if (!(ss >> v.x() >> sep >> v.y() >> sep >> v.z()) || !v.allFinite() || v.cwiseAbs().maxCoeff() > fvg::kMaxCoordinate)
    throw fvg::UsageError(what + ": expected three comma-separated finite numbers, got \"" + text + "\"");
  return v;
}

// The reconstruction centre: --center, else "center" of summary.json beside the surface, else none.
bool FindCenter(const Args& a, Eigen::Vector3d* center) {
  if (!a.center.empty()) {
    *center = ParseVector(a.center, "--center");
    return true;
  }
  const auto summary = std::filesystem::path(a.surface).parent_path() / "summary.json";
  if (std::filesystem::exists(summary)) {
    const fvg::Json json = fvg::ReadJsonFile(summary);
    if (json.contains("center") && json["center"].is_array() && json["center"].size() == 3) {
      for (int i = 0; i < 3; ++i) {
        fvg::Require(json["center"][i].is_number(), summary.string() + ": \"center\" must hold three numbers");
        (*center)[i] = json["center"][i].get<double>();
      }
      fvg::Require(center->allFinite() && center->cwiseAbs().maxCoeff() <= fvg::kMaxCoordinate,
                   summary.string() + ": \"center\" is not finite or beyond the largest coordinate fvg accepts");
      return true;
    }
  }
  return false;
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
  fvg::ParseOptionValues([&] {
    a.planner.objective = fvg::ParsePlannerObjective(a.objective);
    if (a.paper) {  // LocalPlannerOptions::Paper()
      a.planner.restore_feasibility = false;
      a.planner.require_outside_approach = false;
    }
    a.planner.min_contact_height = a.table_clearance;  // the table is z = 0 (SPEC stage 1)
    std::string why;
    fvg::Require(a.planner.Check(&why), "planner options: ", why);
    fvg::Require(a.trajectory.Check(&why), "trajectory options: ", why);
  });
  const fvg::HandModel hand = a.hand.empty() ? fvg::MakeTriFingerHand() : fvg::ReadHandModel(a.hand);

  std::string how;
  const auto surface = ReadSurface(a, &how);
  const double snapshot_points = static_cast<double>(std::max(a.replay_steps, 1) + 1) * surface->positions.size();
  fvg::RequireOption(fvg::limits::kSnapshotPoints.Allows(snapshot_points),
                     "--replay-steps " + std::to_string(a.replay_steps) + " on " + std::to_string(surface->positions.size()) +
                         " points: " + fvg::limits::kSnapshotPoints.Message(snapshot_points));
  const std::filesystem::path out = fvg::OpenOutputFolder(a.out);  // only once the inputs have been read
  fvg::LogInfo("surface " + a.surface + ": " + std::to_string(surface->positions.size()) + " grid points (" + how + ")");
  double max_radius = 0.0;
  for (std::size_t i = 0; i < surface->positions.size(); ++i) {
    if (surface->states[i] == fvg::PointState::kLost) continue;
    max_radius = std::max(max_radius, (surface->positions[i] - surface->center).norm());
  }
  fvg::Require(max_radius > 0, a.surface + ": every point is at the centre");
  const double sphere_radius = a.sphere_radius > 0 ? a.sphere_radius : 1.15 * max_radius;
  fvg::RequireOption(sphere_radius >= max_radius, "--sphere-radius " + std::to_string(sphere_radius) +
                                                      " is smaller than the surface (largest radius " +
                                                      std::to_string(max_radius) + " m)");

  std::vector<fvg::SurfaceSnapshot> sequence;
  if (a.replay_steps > 0) {
    sequence = fvg::MakeCompressionSequence(*surface, sphere_radius, a.replay_steps);
  } else {  // the sphere, then the surface
    sequence = fvg::MakeCompressionSequence(*surface, sphere_radius, 1);
  }
  fvg::LocalGraspPlanner planner(hand, a.planner);
  fvg::Progress progress("planning", sequence.size());
  planner.Initialize(sequence.front());
  for (std::size_t k = 0; k < sequence.size() && !planner.Finished(); ++k) {
    planner.Update(sequence[k]);
    progress.Step(k + 1);
  }
  progress.Done();
  const fvg::PlannerResult& result = planner.Result();
  fvg::Require(result.status != fvg::PlannerStatus::kInitialGraspUnreachable,
               a.surface + ": the hand cannot reach the initial grasp on the sphere (" + result.message + ")");

  fvg::Json grasp = fvg::PlannerResultToJson(result, hand);
  grasp["surface"] = a.surface;
  grasp["objective"] = a.objective;
  grasp["restore_feasibility"] = a.planner.restore_feasibility;
  grasp["replay_steps"] = a.replay_steps;
  grasp["sphere_radius"] = sphere_radius;

  fvg::Json global_json = nullptr;
  if (a.global_search && !result.grasp.contacts.empty()) {
    fvg::SurfaceSnapshot final_surface = sequence.back();
    fvg::LogInfo("global search on the final surface (--no-global-search skips it)");
    const fvg::GlobalSearchResult global =
        fvg::GlobalGraspSearch(hand, result.palm.world_from_palm, final_surface, a.planner, a.global);
    global_json = fvg::GlobalSearchToJson(global, result.grasp, hand);
    grasp["global_search"] = global_json;
  }
  fvg::WriteJsonFile(out / "grasp.json", grasp);

  const auto trajectories = fvg::PlanFingerTrajectories(result, hand, a.trajectory);
  fvg::WriteTrajectories(out, trajectories, a.trajectory);

  fvg::PointCloud contacts;
  for (const auto& c : result.grasp.contacts) {
    contacts.points.push_back(c.position);
    contacts.normals.push_back(c.normal);
  }
  fvg::WritePointCloudPly(out / "contacts.ply", contacts);

  fvg::Json summary = {{"status", fvg::ToString(result.status)},
                       {"message", result.message},
                       {"surface", a.surface},
                       {"hand", hand.name},
                       {"fingers", hand.finger_count()},
                       {"snapshots", result.snapshots},
                       {"moves", result.moves},
                       {"cei_deg", result.grasp.geometry.cei_deg},
                       {"eegi_deg", result.grasp.geometry.eegi_deg},
                       {"prism_area", result.grasp.geometry.prism_area},
                       {"epsilon_l1", result.grasp.wrench.epsilon_l1},
                       {"force_closure", result.grasp.wrench.force_closure},
                       {"discarded", result.discarded.ToJson()},
                       {"planning_time_ms", result.total_time_ms},
                       {"step_time_ms_max", result.step_time_ms.empty() ? 0.0 : *std::max_element(result.step_time_ms.begin(), result.step_time_ms.end())},
                       {"time_ms", total.ElapsedMs()}};
  if (!global_json.is_null()) summary["global_search"] = global_json["summary"];
  fvg::WriteSummary(out, "fvg-plan", summary);
  fvg::LogInfo(std::string("status ") + fvg::ToString(result.status) + ": CEI " + std::to_string(result.grasp.geometry.cei_deg) +
               " deg, EEGI " + std::to_string(result.grasp.geometry.eegi_deg) + " deg, epsilon " +
               std::to_string(result.grasp.wrench.epsilon_l1));
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  return fvg::RunApp(
      "fvg-plan", "Plan a precision grasp on a reconstructed surface (local planner, paper Section IV)", argc, argv,
      [&](CLI::App& app) {
        app.add_option("--surface", a.surface, "surface.ply from fvg-reconstruct (or any point cloud PLY)")->required();
        app.add_option("--out", a.out, "output folder")->required();
        app.add_option("--hand", a.hand, "hand description JSON (default: the built-in TriFinger-like hand, datasets/hands/trifinger.json)");
        app.add_option("--center", a.center, "reconstruction centre x,y,z (default: summary.json beside the surface, else the mean point)");
        app.add_option("--replay-steps", a.replay_steps, "compression snapshots replayed from the sphere to the surface (0: sphere then surface)")
            ->check(fvg::WithinLimit(0, fvg::limits::kReplaySteps));
        app.add_option("--sphere-radius", a.sphere_radius, "initial sphere radius (m; default 1.15 x the largest surface radius)")
            ->check(CLI::PositiveNumber & CLI::Range(0.0, fvg::kMaxCoordinate));
        app.add_option("--objective", a.objective, "area (paper: largest outer triangle) or penalized (area x (1 - w (CEI/Phi + EEGI/Phi)/2))");
        app.add_flag("--paper", a.paper, "the paper's rule exactly: no feasibility restoration when every neighbour fails, no approach-side test");
        app.add_option("--table-clearance", a.table_clearance, "contacts must be this high above the table z = 0 (m); a large negative value disables it");
        app.add_option("--max-cei", a.planner.max_cei_deg, "Phi_CEI in degrees");
        app.add_option("--max-eegi", a.planner.max_eegi_deg, "Phi_EEGI in degrees");
        app.add_option("--safety-distance", a.planner.safety_distance, "minimum fingertip distance (m)");
        app.add_option("--max-finger-condition", a.planner.max_finger_condition, "local kinematic index: finger Jacobian condition bound");
        app.add_option("--max-hand-condition", a.planner.max_hand_condition, "global kinematic index: hand Jacobian condition bound");
        app.add_option("--k-neighbors", a.planner.normals.k_neighbors, "PCL normal estimation: k nearest neighbours");
        app.add_option("--normal-radius", a.planner.normals.radius, "PCL normal estimation: radius (m), overrides k when > 0");
        app.add_option("--friction", a.planner.wrench.friction, "friction coefficient mu for epsilon / force closure");
        app.add_option("--cone-edges", a.planner.wrench.cone_edges, "edges of the friction cones");
        app.add_option("--ik-gain", a.planner.ik.gain, "CLIK gain");
        app.add_option("--ik-iterations", a.planner.ik.max_iterations, "CLIK iterations");
        app.add_option("--ik-tolerance", a.planner.ik.tolerance, "CLIK tolerance (m)");
        app.add_option("--floating-distance", a.trajectory.floating_distance, "delta_f (m)");
        app.add_option("--smoothing", a.trajectory.smoothing_half_window, "low-pass filter half window (via points)");
        app.add_option("--global-normal-tolerance", a.global.normal_tolerance_deg, "global search pruning: normal cone (deg)");
        app.add_flag("!--no-global-search", a.global_search, "skip the global search on the final surface");
      },
      [&] { Run(a); });
}
