#pragma once
// The local grasp planner of the paper (Section IV; SPEC stage 8), as a stepping API:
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
// neighbours" (9^n for n fingers) is filtered by the local kinematic index (CLIK reach, joint
// limits, finger Jacobian condition), the global kinematic index (fingertip safety distance,
// hand Jacobian condition), CEI and EEGI; the one with the largest outer triangle becomes the new
// target when it beats the current one. Every rejected combination is counted by its reason.
#include <Eigen/Core>
#include <array>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "fvg/core/json.h"
#include "fvg/core/rigid3.h"
#include "fvg/core/surface.h"
#include "fvg/grasp/normals.h"
#include "fvg/grasp/quality.h"
#include "fvg/hand/hand.h"
#include "fvg/hand/kinematics.h"

namespace fvg {

// How the passing candidates are ranked.
enum class PlannerObjective {
  kPrismArea,      // the paper: the largest outer triangle among those within Phi_CEI / Phi_EEGI
  kPenalizedArea,  // area * (1 - w * (CEI / Phi_CEI + EEGI / Phi_EEGI) / 2): the thresholds become a
                   // soft pull toward the equilateral, coplanar grasp Mirtich-Canny rank first
};
const char* ToString(PlannerObjective objective);
PlannerObjective ParsePlannerObjective(const std::string& text);  // "area" | "penalized"

struct LocalPlannerOptions {
  PlannerObjective objective = PlannerObjective::kPrismArea;
  double penalty_weight = 1.0;       // w of kPenalizedArea, in [0, 1]
  double max_cei_deg = 15.0;         // Phi_CEI (paper)
  double max_eegi_deg = 10.0;        // Phi_EEGI (paper)
  double safety_distance = 0.015;    // metres between any two fingertips
  double max_finger_condition = 25;  // local kinematic index: finger Jacobian condition number
  double max_hand_condition = 50;    // global kinematic index: hand Jacobian condition number
  // Beyond the paper (fingertips only are modelled, so a finger could "reach through" the
  // object): the joint before the fingertip must lie on the outer side of the contact's tangent
  // plane, (p_last_joint - p) . n > 0, i.e. the last link arrives from outside.
  bool require_outside_approach = true;
  // Contacts lower than this world z are dropped (SPEC: the table is z = 0; fvg-plan uses a
  // fingertip's clearance above it). -inf: no table.
  double min_contact_height = -std::numeric_limits<double>::infinity();
  double initial_azimuth_deg = 0.0;  // palm yaw: finger i's initial contact at its base azimuth + this
  int max_moves_per_snapshot = 1000; // safety bound on target changes within one snapshot
  double min_relative_gain = 1e-9;   // a candidate beats the target when area > (1 + gain) * area
  bool stop_when_all_dropped = true; // SPEC: the search ends when every candidate is dropped
  // Beyond the paper: when the target has become unacceptable on a new surface (its normals
  // changed) and none of its 9^n neighbour combinations passes, move instead to the kinematically
  // valid combination with the smallest threshold violation
  //   V = max(0, CEI - Phi_CEI) / Phi_CEI + max(0, EEGI - Phi_EEGI) / Phi_EEGI
  // while V decreases (feasibility restoration); every candidate is dropped only when V cannot
  // decrease there and no single finger moved within `restore_rings` rings lowers it (a flat
  // face is a plateau of V: the wider single-finger search steps off it). false = the paper's
  // rule (LocalPlannerOptions::Paper()); the objective itself is the paper's by default.
  bool restore_feasibility = true;
  int restore_rings = 6;
  // SPEC stage 7: normals by PCL. true: use SurfaceSnapshot::normals when filled (e.g. fvg_recon's
  // grid normals, cheaper) instead.
  bool use_snapshot_normals = false;
  ClikOptions ik;
  PalmSearchOptions palm;
  NormalEstimationOptions normals;
  WrenchQualityOptions wrench;       // epsilon / force closure reported for the targets
  bool Check(std::string* why = nullptr) const;
  // The paper's rule exactly: no feasibility restoration (ends when the 9^n neighbours all fail)
  // and no approach-side test.
  static LocalPlannerOptions Paper() {
    LocalPlannerOptions o;
    o.restore_feasibility = false;
    o.require_outside_approach = false;
    return o;
  }
};

enum class PlannerStatus {
  kNotStarted,              // Initialize not called
  kRunning,                 // waiting for more snapshots
  kConverged,               // reconstruction ended and the target no longer changes
  kAllCandidatesDropped,    // every candidate (the target included) failed a criterion
  kInitialGraspUnreachable, // no palm pose reaches the initial grasp on the sphere
};
const char* ToString(PlannerStatus status);

// Why a combination was rejected (the first criterion it failed, in this order).
enum class DiscardReason : int {
  kLostPoint = 0,      // a contact on a lost grid point (no surface there)
  kUnreachable,        // local kinematic index: CLIK did not converge (out of reach)
  kJointLimits,        // local kinematic index: solution outside the joint limits
  kFingerCondition,    // local kinematic index: finger Jacobian condition too large
  kApproachSide,       // local kinematic index: the last link would come from inside the surface
  kBelowMinHeight,     // contact below min_contact_height (the table the object rests on)
  kSafetyDistance,     // global kinematic index: two fingertips closer than the safety distance
  kHandCondition,      // global kinematic index: hand Jacobian condition too large
  kDegenerate,         // collinear contacts, a normal along the grip-plane normal, or an unbounded outer polygon
  kCei,                // CEI above Phi_CEI
  kEegi,               // EEGI above Phi_EEGI
  kCount
};
const char* ToString(DiscardReason reason);

struct DiscardCounts {
  std::array<long long, static_cast<int>(DiscardReason::kCount)> by_reason{};
  long long passed = 0;     // passed every criterion (candidates for the largest outer triangle)
  long long evaluated = 0;  // = passed + sum(by_reason)
  void Add(DiscardReason reason) { ++by_reason[static_cast<int>(reason)]; ++evaluated; }
  void AddPassed() { ++passed; ++evaluated; }
  void Merge(const DiscardCounts& other);
  long long operator[](DiscardReason reason) const { return by_reason[static_cast<int>(reason)]; }
  Json ToJson() const;
};

struct GraspContact {
  int grid_index = -1;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // outward
  Eigen::VectorXd joints;                            // finger joints reaching it (radians)
  double finger_condition = 0.0;
};

struct Grasp {
  std::vector<GraspContact> contacts;  // one per finger, in finger order
  GraspGeometry geometry;
  double hand_condition = 0.0;
  double score = 0.0;                  // the planner's objective (prism area for the paper's)
  bool acceptable = false;             // passes every criterion of the planner
  std::string rejection;               // the reason when not acceptable
  WrenchQuality wrench;                // filled for reported grasps (not for every candidate)
  std::vector<int> indices() const;
};

// One entry of the sequence of targets (the via points of the finger trajectories).
struct TargetRecord {
  int snapshot_iteration = 0;
  int move = 0;                 // 0: the target moved onto the new snapshot; k: k-th improvement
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

struct PlannerResult {
  PlannerStatus status = PlannerStatus::kNotStarted;
  std::string message;
  Grasp initial_grasp;           // ideal grasp on the continuous sphere (before grid snapping)
  Grasp grasp;                   // the final target (the best grasp found, on the newest surface it was valid on)
  PalmSearchResult palm;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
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
  LocalGraspPlanner(HandModel hand, LocalPlannerOptions options = {});
  ~LocalGraspPlanner();

  // Initial grasp on the sphere of the first snapshot (centre c, radius = mean distance of its
  // non-lost points): the horizontal plane through c, finger i's contact at its base azimuth
  // (120 deg apart for the three-finger hand), snapped to the nearest grid points; palm pose by
  // ChoosePalmPose. Returns false (status kInitialGraspUnreachable) when no palm pose works.
  bool Initialize(const SurfaceSnapshot& first);
  // Moves the target onto `snapshot` and iterates to a local optimum there.
  PlannerStepResult Update(const SurfaceSnapshot& snapshot);
  bool Finished() const;
  PlannerStatus status() const;
  const PlannerResult& Result() const;
  const HandModel& hand() const;
  const LocalPlannerOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Threaded mode (SPEC stage 10): runs the planner on the newest snapshot of `channel` until it
// finishes or a final snapshot has been planned. `first` initialises it. Blocks.
const PlannerResult& RunPlannerOnChannel(LocalGraspPlanner& planner, const SnapshotChannel& channel);

// Evaluates a given grasp of `hand` on a surface (IK seeded at rest), with the planner's criteria
// (used by tests and the global search). `indices[i]` is finger i's contact.
Grasp EvaluateGraspOnSurface(const HandModel& hand, const Rigid3d& world_from_palm,
                             const std::vector<Eigen::Vector3d>& positions,
                             const std::vector<Eigen::Vector3d>& normals, const std::vector<int>& indices,
                             const LocalPlannerOptions& options, DiscardReason* reason = nullptr);

Json GraspToJson(const Grasp& grasp, const HandModel& hand);
Json PlannerResultToJson(const PlannerResult& result, const HandModel& hand);

}  // namespace fvg
