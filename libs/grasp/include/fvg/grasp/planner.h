#pragma once
// The local grasp planner of the paper (Section IV; stage 8), as a stepping API:
//
//   LocalGraspPlanner planner(hand, options);
//   planner.Initialize(first_snapshot);            // initial grasp on the sphere, palm pose
//   for (each new snapshot s) {                    // lock-step, or newest-wins in a thread
//     PlannerStepResult step = planner.Update(s);  // iterate to a local optimum on s
//     if (planner.Finished()) break;
//   }
//   const PlannerResult& result = planner.Result();
//
// Per snapshot the current target's contacts are moved virtually onto the new surface (same
// grid indices); then, repeatedly, every combination of "each contact or one of its 8 ring
// neighbours" (9^n for n fingers) is checked against the criteria of fvg/grasp/criteria.h (local
// kinematic index, link collisions, global kinematic index, CEI, EEGI), and the best passing one
// by the objective becomes the new target when it beats the current one. Every rejected
// combination is counted by its reason.
#include <Eigen/Core>
#include <array>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fvg/core/json.h"
#include "fvg/core/rigid3.h"
#include "fvg/core/surface.h"
#include "fvg/grasp/criteria.h"
#include "fvg/grasp/normals.h"
#include "fvg/grasp/quality.h"
#include "fvg/hand/hand.h"
#include "fvg/hand/kinematics.h"

namespace fvg {

// How the passing candidates are ranked: every objective is a score (Grasp::score), the larger
// the better (docs/planner.md: what each does and why the default). They use the deviation from
// Mirtich-Canny's force optimum, normalised by the thresholds,
//   D = (CEI / Phi_CEI + EEGI / Phi_EEGI) / 2   (0: coplanar, equilateral normals; 1: on both thresholds),
// and the prism (outer triangle) area, also as a_n = area / (3 sqrt(3) lambda^2): the area relative
// to the equilateral triangle around the object's bounding circle (lambda: ObjectTorqueScale).
enum class PlannerObjective {
  // Mirtich-Canny's order, forces first, then torques, in its weighted form:
  // score = margin * a_n - D. A grasp with a smaller D wins unless the other's prism is larger
  // by more than (difference of D) / margin: a prism can make up for at most `margin` of D
  // (lexicographic_margin), so between grasps whose D differ by less the larger prism wins.
  kLexicographic,
  kPaperArea,   // the paper's literal rule: score = area, the largest outer triangle under the thresholds
  kPenalized,   // score = area * (1 - w D)
};
const char* ToString(PlannerObjective objective);  // "lexicographic" | "paper-area" | "penalized"
// Throws fvg::Error naming the accepted values.
PlannerObjective ParsePlannerObjective(const std::string& text);
std::vector<std::string> PlannerObjectiveNames();

// The normal error margin of LocalPlannerOptions::wrench (deg).
inline constexpr double kDefaultNormalMarginDeg = 10.0;

struct LocalPlannerOptions {
  PlannerObjective objective = PlannerObjective::kLexicographic;
  // kLexicographic: the most of D a prism can make up for (docs/planner.md: why 0.1).
  double lexicographic_margin = 0.1;
  double penalty_weight = 1.0;       // w of kPenalized, in [0, 1]
  double max_cei_deg = 15.0;         // Phi_CEI (paper)
  double max_eegi_deg = 10.0;        // Phi_EEGI (paper)
  double safety_distance = 0.015;    // metres between any two fingertips (> 0)
  double max_finger_condition = 25;  // local kinematic index: finger Jacobian condition number
  double max_hand_condition = 50;    // global kinematic index: hand Jacobian condition number
  // Beyond the paper (fingertips only are modelled, so a finger could "reach through" the
  // object): the joint before the fingertip must lie on the outer side of the contact's tangent
  // plane, (p_last_joint - p) . n > 0, i.e. the last link arrives from outside.
  bool require_outside_approach = true;
  // Beyond the paper: finger links as capsules (FingerModel::link_radius) must not touch the
  // surface points (the fingertip pad excepted) nor each other.
  bool check_link_collisions = true;
  // Contacts lower than this world z are dropped (the table is z = 0; fvg-plan and fvg-run
  // use a fingertip's clearance above it, kDefaultTableClearance). -inf: no table.
  double min_contact_height = -std::numeric_limits<double>::infinity();
  double initial_azimuth_deg = 0.0;  // palm yaw: finger i's initial contact at its base azimuth + this
  int max_moves_per_snapshot = 1000; // safety bound on target changes within one snapshot
  double min_relative_gain = 1e-9;   // a candidate beats the target when its value > (1 + gain) * the target's
  bool stop_when_all_dropped = true; // the search ends when every candidate is dropped
  // 9^n combinations per move for n fingers: hands whose neighbourhood is larger than this are
  // refused when the planner is built (a 12-finger hand would need 9^12 = 2.8e11 per move).
  // 0 = fvg's limit limits::kGraspCombinations (1e6, or FVG_MAX_GRASP_COMBINATIONS).
  double max_combinations_per_move = 0;
  // Beyond the paper: when the target has become unacceptable on a new surface (its normals
  // changed) and none of its 9^n neighbour combinations passes, move instead to the kinematically
  // valid combination with the smallest threshold violation
  //   V = max(0, CEI - Phi_CEI) / Phi_CEI + max(0, EEGI - Phi_EEGI) / Phi_EEGI
  // while V decreases (feasibility restoration); every candidate is dropped only when V cannot
  // decrease there and no single finger moved within `restore_rings` rings lowers it (a flat
  // face is a plateau of V: the wider single-finger search steps off it). false = the paper's
  // rule (LocalPlannerOptions::Paper()).
  bool restore_feasibility = true;
  int restore_rings = 6;
  // Stage 7: normals by PCL. true: use SurfaceSnapshot::normals when filled (e.g. fvg_recon's
  // grid normals, cheaper) instead.
  bool use_snapshot_normals = false;
  ClikOptions ik;
  PalmSearchOptions palm;
  NormalEstimationOptions normals;
  // Epsilon and force closure of the reported grasps. A grasp holds (GraspHolds) when it is force
  // closure with a normal error margin (robust_force_closure): the hull's normals differ from
  // the object's by several degrees where the views leave it loose (docs/planner.md: the
  // measured errors and why 10 deg).
  WrenchQualityOptions wrench{.normal_margin_deg = kDefaultNormalMarginDeg};
  bool Check(std::string* why = nullptr) const;
  // The paper's rule exactly: its objective (kPaperArea), no feasibility restoration (ends when
  // the 9^n neighbours all fail), no approach-side test, no link collisions.
  static LocalPlannerOptions Paper();
  void ApplyPaperRule();  // the same on these options (their other fields kept)
};

// The table clearance fvg-plan and fvg-run give min_contact_height (m above z = 0).
inline constexpr double kDefaultTableClearance = 0.01;

// D, a_n and the score of the objectives above (torque_scale: lambda of the surface).
double ForceDeviation(const GraspGeometry& geometry, const LocalPlannerOptions& options);
double NormalizedPrismArea(double prism_area, double torque_scale);
double ObjectiveScore(const GraspGeometry& geometry, const LocalPlannerOptions& options, double torque_scale);

// Torque scale lambda of epsilon for a surface: the largest distance from its centre to a
// non-lost point (one length per object, as GraspIt!'s max radius). options.wrench.torque_scale,
// when positive, is used instead (ScaledWrenchOptions).
double ObjectTorqueScale(const SurfaceSnapshot& surface);
WrenchQualityOptions ScaledWrenchOptions(const WrenchQualityOptions& options, const SurfaceSnapshot& surface);

enum class PlannerStatus {
  kNotStarted,              // Initialize not called
  kRunning,                 // waiting for more snapshots
  kConverged,               // reconstruction ended and the target no longer changes
  kAllCandidatesDropped,    // every candidate (the target included) failed a criterion
  kInitialGraspUnreachable, // no palm pose reaches the initial grasp on the sphere
};
const char* ToString(PlannerStatus status);

struct GraspContact {
  int grid_index = -1;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // outward
  Eigen::VectorXd joints;                            // finger joints reaching it (radians)
  // What the contact criteria measured (NaN: not reached, an earlier criterion failed).
  bool lost = false;
  double ik_error = std::numeric_limits<double>::quiet_NaN();            // m
  double joint_limit_excess = std::numeric_limits<double>::quiet_NaN();  // rad beyond the nearest limit (0 inside)
  double finger_condition = std::numeric_limits<double>::quiet_NaN();
  double approach_clearance = std::numeric_limits<double>::quiet_NaN();  // (last joint - p) . n, m
  double link_surface_clearance = std::numeric_limits<double>::quiet_NaN();  // m (> horizon: reported as the horizon)
};

struct Grasp {
  std::vector<GraspContact> contacts;  // one per finger, in finger order
  GraspGeometry geometry;
  double min_fingertip_distance = std::numeric_limits<double>::quiet_NaN();
  double link_clearance = std::numeric_limits<double>::quiet_NaN();  // between fingers' capsules, m
  double hand_condition = std::numeric_limits<double>::quiet_NaN();
  double deviation = 0.0;              // D (ForceDeviation)
  double score = 0.0;                  // the objective's value (PlannerObjective)
  bool acceptable = false;             // passes every criterion of the planner
  std::optional<DiscardReason> rejection;  // the first criterion it fails when not acceptable
  WrenchQuality wrench;                // filled for the reported grasp once the search has ended (and the initial one)
  int snapshot_iteration = -1;         // the surface it was evaluated on
  std::vector<int> indices() const;
  std::string RejectionName() const;   // "" when acceptable
};

// One entry of the sequence of targets (the via points of the finger trajectories).
struct TargetRecord {
  int snapshot_iteration = 0;
  int move = 0;                 // 0: the target moved onto the new snapshot; k: k-th move there
  std::vector<int> indices;
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Vector3d> normals;
  double cei_deg = 0.0, eegi_deg = 0.0, prism_area = 0.0;
  bool acceptable = false;
};

struct PlannerStepResult {
  int snapshot_iteration = 0;
  bool snapshot_final = false;
  int moves = 0;                // target changes on this snapshot
  int restorations = 0;         // moves made by feasibility restoration
  bool target_changed = false;
  PlannerStatus status = PlannerStatus::kRunning;
  Grasp target;
  DiscardCounts discarded;      // combinations of this step only
  long long ik_solves = 0;
  double time_ms = 0.0;
};

// Which search produced the reported grasp.
enum class GraspSource {
  kLocal,                // the local planner, as the method runs it
  kRestartedFromGlobal,  // the local grasp did not hold on the final surface; the planner climbed again
                         // there from the global search's best grasp (LocalGraspPlanner::RestartOnFinalSurface)
};
const char* ToString(GraspSource source);  // "local" | "restarted_from_global"

// A restart on the final surface (beyond the paper): why it ran, where from, what it found.
struct RestartRecord {
  std::string reason;      // the local grasp's failure on the final surface
  bool found = false;      // a grasp that holds was reached (GraspHolds; it is then the reported one)
  std::vector<int> start;  // grid indices climbed from (empty: there was no acceptable start)
  int moves = 0;
  long long ik_solves = 0;
  DiscardCounts discarded;  // of the restart's scans (not in PlannerResult::discarded)
  double time_ms = 0.0;     // included in PlannerResult::total_time_ms
  Grasp local_grasp;       // the local search's grasp on the final surface (its failure report)
  // The restart climbed with a palm chosen for the final surface (ChoosePalmForSurface), not the
  // one the local search kept from the sphere; then PlannerResult::palm is that palm.
  bool palm_rechosen = false;
  Rigid3d local_palm;      // the local search's palm (world_from_palm)
};

struct PlannerResult {
  PlannerStatus status = PlannerStatus::kNotStarted;
  std::string message;
  Grasp initial_grasp;           // ideal grasp on the continuous sphere (before grid snapping)
  // The reported grasp, always evaluated on the newest surface the planner was given (the final
  // one once it has finished): after kAllCandidatesDropped it is the last acceptable target
  // re-scored on that surface (it may then fail a criterion there: grasp.acceptable says so).
  Grasp grasp;
  GraspSource source = GraspSource::kLocal;  // which search produced `grasp`
  std::optional<RestartRecord> restart;      // when a restart ran (found or not)
  int dropped_at_iteration = -1; // kAllCandidatesDropped: the snapshot where the search ended
  int last_acceptable_iteration = -1;  // snapshot where the reported contacts last passed every criterion
  PalmSearchResult palm;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double torque_scale = 0.0;     // lambda of the reported epsilon (m)
  std::vector<TargetRecord> targets;
  DiscardCounts discarded;       // totals over every step
  int snapshots = 0;
  int moves = 0;
  long long ik_solves = 0;
  std::vector<double> step_time_ms;
  double total_time_ms = 0.0;
};

class LocalGraspPlanner {
 public:
  // Throws fvg::Error for an invalid hand or options, and when the hand's 9^n neighbourhood
  // exceeds options.max_combinations_per_move (by default fvg's FVG_MAX_GRASP_COMBINATIONS limit).
  LocalGraspPlanner(HandModel hand, LocalPlannerOptions options = {});
  ~LocalGraspPlanner();

  // Initial grasp on the sphere of the first snapshot (centre c, radius = mean distance of its
  // non-lost points): the horizontal plane through c, finger i's contact at its base azimuth
  // (120 deg apart for the three-finger hand), snapped to the nearest grid points; palm pose by
  // ChoosePalmPose. Returns false (status kInitialGraspUnreachable) when no palm pose works.
  bool Initialize(const SurfaceSnapshot& first);
  // Moves the target onto `snapshot` and iterates to a local optimum there. Once every candidate
  // has been dropped the search is over; later snapshots only re-score the held grasp, so that
  // the reported figures are those of the newest (finally the last) surface.
  PlannerStepResult Update(const SurfaceSnapshot& snapshot);
  // True once a final snapshot has been planned (or the initial grasp was unreachable).
  bool Finished() const;
  // Beyond the paper, once Finished() on `final_surface` (the snapshot the planner finished on):
  // when the reported grasp does not hold there (GraspHolds: it fails a criterion, or passes them
  // all without force closure), climbs again on that surface from `start`
  // (a grasp on it, e.g. GlobalGraspSearch's best; its joints seed the IK) with the same
  // criteria, objective and neighbour moves. A result that holds becomes the reported grasp
  // (source kRestartedFromGlobal, scored on the final surface, the climb appended to the
  // targets so the trajectories end on it); otherwise, or when `start` is null (no acceptable
  // grasp to start from), the local grasp and its failure stay.
  // Result().restart records either way. Returns true when the reported grasp changed. Throws
  // fvg::Error before Finished(), for a non-final surface, or when the local grasp holds.
  // `palm`, when given, replaces the palm for the restart (the start grasp must have been found
  // with it, e.g. GlobalGraspSearch with palm->world_from_palm); it is kept only when the restart
  // finds a grasp that holds.
  bool RestartOnFinalSurface(const SurfaceSnapshot& final_surface, const Grasp* start,
                             const PalmSearchResult* palm = nullptr);
  // True once the search has ended (Finished, or every candidate dropped).
  bool SearchEnded() const;
  PlannerStatus status() const;
  const PlannerResult& Result() const;
  const HandModel& hand() const;
  const LocalPlannerOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Beyond the paper: a palm pose for grasping `surface` itself rather than the sphere the search
// started on. The paper fixes the palm for the initial grasp on the sphere around the compression
// centre; when that centre is low in a tall object, or the sphere much larger than the object,
// that palm can sit inside the object or out of the fingers' reach of every surface point. Here
// the initial grasp's plane is horizontal through the surface's bounding box, at one of nine
// heights (a tenth of the box apart, above the table clearance); each finger's contact is the
// point within a band of the plane whose estimated normal points most along the finger's base
// azimuth; planes whose contacts' normals align best come first, and ChoosePalmPose places the
// palm above, preferring heights where every finger passes the contact criteria (links clear of
// the surface). The first plane with such a palm wins, else the best-aligned reachable one
// (accepted = false). found = false with a message when none is reachable. `contact_indices`
// (optional) receives the chosen contacts' grid indices.
PalmSearchResult ChoosePalmForSurface(const HandModel& hand, const SurfaceSnapshot& surface,
                                      const LocalPlannerOptions& options, std::vector<int>* contact_indices = nullptr);

// A grasp to report: it passes every criterion of the planner and is force closure with the
// planner's normal error margin (wrench.robust_force_closure; its wrench filled, as for a
// reported grasp). CEI/EEGI are proxies; a grasp that cannot resist every wrench is no grasp.
bool GraspHolds(const Grasp& grasp);
// Why an acceptable grasp does not hold ("is not force closure", "is force closure, but not
// with the normal error margin of 10 deg"), or which criterion it fails.
std::string WhyNotHolding(const Grasp& grasp);

// Threaded mode (stage 10): runs the planner on the newest snapshot of `channel` until a
// final snapshot has been planned. Initialises it on the first snapshot when needed. Blocks.
const PlannerResult& RunPlannerOnChannel(LocalGraspPlanner& planner, const SnapshotChannel& channel);

// Evaluates a given grasp of `hand` on a surface (IK seeded at rest) with the planner's
// criteria and objective; `indices[i]` is finger i's contact. Fills grasp.wrench with the
// surface's torque scale (ScaledWrenchOptions).
Grasp EvaluateGraspOnSurface(const HandModel& hand, const Rigid3d& world_from_palm, const SurfaceSnapshot& surface,
                             const std::vector<Eigen::Vector3d>& normals, const std::vector<int>& indices,
                             const LocalPlannerOptions& options);

}  // namespace fvg
