#pragma once
// The neighbour search shared by the local planner and the global search (not installed): the
// criteria of fvg/grasp/criteria.h evaluated per contact (cached per finger and grid point for
// one surface) and per combination, the objectives' ranking, and the hill climb over the 9^n
// combinations of "each contact or one of its ring neighbours".
#include <Eigen/Core>
#include <array>
#include <deque>
#include <functional>
#include <limits>
#include <map>
#include <vector>

#include "fvg/grasp/collision.h"
#include "fvg/grasp/normals.h"
#include "fvg/grasp/planner.h"

namespace fvg::internal {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The contact criteria of one finger on one surface point.
struct CandidateEval {
  bool ok = false;
  DiscardReason reason = DiscardReason::kLostPoint;  // the first failing criterion when !ok
  int grid_index = -1;
  bool lost = false;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  Eigen::VectorXd joints;
  double ik_error = kNaN;
  double joint_limit_excess = kNaN;
  double condition = kNaN;
  double approach_clearance = kNaN;
  double link_surface_clearance = kNaN;
  double sigma_max = 0.0;
  double sigma_min = 0.0;
  FingerCapsules links;  // when the IK converged and links are checked
};

// The combination criteria of one combination whose contacts passed theirs.
struct ComboEval {
  bool passed = false;
  DiscardReason reason = DiscardReason::kSafetyDistance;
  GraspGeometry geometry;  // CEI/EEGI once reached, the outer polygon when passed (no vertices)
  double min_fingertip_distance = kNaN;
  double link_clearance = kNaN;
  double hand_condition = kNaN;
  double deviation = kNaN;
};

// How a scan ranks passing combinations (by Grasp::score, larger is better) and when one beats
// the target.
struct Ranking {
  double min_relative_gain = 1e-9;
  bool Better(double score_a, double score_b) const;
  // By more than the relative gain (of |target|: scores of kLexicographic can be negative).
  bool Beats(double candidate, double target) const;
};

class NeighbourSearch;

// What a criterion's measure (GraspCriterion::measure, the list in criteria.cpp) works on: one
// finger's contact on one point, or one combination of contacts that passed theirs. The stages
// several criteria share (the finger's IK, its Jacobian, its capsules; the grip-plane indices,
// the outer polygon) are computed on first use, in list order; each writes its record fields.
class CriterionContext {
 public:
  CriterionContext(NeighbourSearch& search, int finger, const Eigen::VectorXd& seed, CandidateEval* contact)
      : search_(search), finger_(finger), seed_(&seed), contact_(contact) {}
  CriterionContext(NeighbourSearch& search, const CandidateEval* const* contacts, ComboEval* combination)
      : search_(search), contacts_(contacts), combination_(combination) {}

  bool links_checked() const;

  // Contact criteria.
  CandidateEval& contact() { return *contact_; }
  void SolveIk();                 // joints, condition, ik_error
  double JointLimitExcess();      // of the IK solution
  void FingerJacobian();          // sigma_max, sigma_min (the hand condition's)
  double ApproachClearance();     // (last joint - p) . n, after building the finger's capsules
  double LinkSurfaceClearance();  // the capsules against the surface found so far

  // Combination criteria.
  ComboEval& combination() { return *combination_; }
  double MinFingertipDistance();  // 0 when two fingers share a point
  double LinkClearance();         // between two fingers' capsules (stops at the first overlap)
  double HandCondition();
  const GraspGeometry& GripPlane();  // the contacts' CEI, EEGI (geometry.degenerate: none)
  const GraspGeometry& OuterPolygon();

 private:
  NeighbourSearch& search_;
  int finger_ = -1;
  const Eigen::VectorXd* seed_ = nullptr;
  CandidateEval* contact_ = nullptr;
  const CandidateEval* const* contacts_ = nullptr;
  ComboEval* combination_ = nullptr;
};

class NeighbourSearch {
 public:
  NeighbourSearch(const HandModel& hand, const LocalPlannerOptions& options);

  const HandModel& hand() const { return hand_; }
  const LocalPlannerOptions& options() const { return options_; }
  void SetPalm(const Rigid3d& world_from_palm) {
    // Whether the palm is inside depends on its position only (palm poses are tried in turns
    // about one position).
    if (world_from_palm.translation != world_from_palm_.translation) palm_inside_known_ = false;
    world_from_palm_ = world_from_palm;
  }
  const Rigid3d& palm() const { return world_from_palm_; }

  // A new surface: clears the caches. `normals` (one per point, outward) when the caller has
  // them; otherwise the snapshot's (use_snapshot_normals) or PCL's, estimated on demand.
  void SetSurface(const SurfaceSnapshot& surface, const std::vector<Eigen::Vector3d>* normals = nullptr);
  const SurfaceSnapshot& surface() const { return *surface_; }
  bool Lost(int gi) const { return !surface_->states.empty() && surface_->states[gi] == PointState::kLost; }
  Eigen::Vector3d Outward(int gi) const;
  Eigen::Vector3d Normal(int gi);

  // Contact criteria at any point (not cached) and at grid point gi (cached per finger).
  CandidateEval EvaluateContact(int finger, int grid_index, const Eigen::Vector3d& position,
                                const Eigen::Vector3d& normal, const Eigen::VectorXd& seed);
  const CandidateEval& Candidate(int finger, int grid_index, const Eigen::VectorXd& seed);
  // Candidate() for many (finger, grid point, seed) at once: those not yet evaluated on this
  // surface (the first request of a pair wins, as in Candidate) are evaluated in parallel and
  // cached, so that the Candidate() calls that follow, in any order, find exactly what they would
  // have computed one by one (each evaluation depends only on its point, normal and seed; the
  // normals and the palm's inside test are made ready first).
  struct CandidateRequest {
    int finger;
    int grid_index;
    const Eigen::VectorXd* seed;
  };
  void PrefetchCandidates(const std::vector<CandidateRequest>& requests);
  // Combination criteria for contacts that passed theirs. Returns out->passed.
  bool EvaluateCombination(const CandidateEval* const* contacts, ComboEval* out);
  // The full record of a combination (every criterion's value, rejection, geometry with vertices).
  Grasp MakeGrasp(const std::vector<const CandidateEval*>& contacts);
  Grasp EvaluateIndices(const std::vector<int>& indices, const std::vector<Eigen::VectorXd>& seeds);
  double Score(const GraspGeometry& geometry, double deviation) const;
  double Deviation(const GraspGeometry& geometry) const;
  Ranking ObjectiveRanking() const;

  long long ik_solves() const { return ik_solves_; }
  void ResetIkSolves() { ik_solves_ = 0; }

  // The hill climb from `start` (a grasp on the current surface) to a local optimum of the
  // objective. `on_move` sees every new target. Restoration as LocalPlannerOptions describes;
  // `final_surface`: no later surface will come (the plateau search of kLexicographic).
  struct ClimbResult {
    Grasp grasp;
    int moves = 0;
    int restorations = 0;
    bool all_dropped = false;
  };
  ClimbResult Climb(Grasp start, bool allow_restoration, bool final_surface, DiscardCounts* counts,
                    const std::function<void(const Grasp&)>& on_move = {});

 private:
  friend class CriterionContext;
  // Walks the criteria of `scope` in list order until one fails (its reason in *failed).
  bool PassesCriteria(CriterionScope scope, CriterionContext& context, DiscardReason* failed) const;
  std::array<bool, kDiscardReasonCount> enabled_{};     // GraspCriterion::enabled, threshold for this
  std::array<double, kDiscardReasonCount> thresholds_{};  // hand and these options

  struct ScanResult {
    std::vector<const CandidateEval*> best;
    double best_deviation = kNaN, best_area = kNaN, best_score = kNaN;
    std::vector<const CandidateEval*> least_violating;
    double least_violation = std::numeric_limits<double>::infinity();
    // Keeps `combo` when it ranks first so far (a passing combination) or violates least.
    void OfferPassed(const std::vector<const CandidateEval*>& combo, const ComboEval& e, double score,
                     const Ranking& ranking);
    void OfferViolating(const std::vector<const CandidateEval*>& combo, double violation);
  };
  // Every combination of the neighbourhood of `centre` (its contacts and their rings), except
  // those made only of points of `previous` (per finger; already ranked against the centre).
  ScanResult Scan(const Grasp& centre, const Ranking& ranking, const std::vector<std::vector<int>>* previous,
                  bool track_violation, DiscardCounts* counts);
  // Each finger failing its contact criteria moved to its nearest passing point within
  // restore_rings rings (false when a finger has none, or none failed).
  bool RepairContacts(const Grasp& centre, std::vector<const CandidateEval*>* repaired);
  // One finger at a time moved anywhere within restore_rings rings of its contact.
  ScanResult WideScan(const Grasp& centre, const Ranking& ranking, DiscardCounts* counts);
  std::vector<std::vector<int>> NeighbourhoodOf(const Grasp& centre) const;
  // Climb from an acceptable target while a neighbour beats it.
  int ClimbRanking(Grasp* target, const Ranking& ranking, int moves_left, DiscardCounts* counts,
                   const std::function<void(const Grasp&)>& on_move);
  double Violation(const GraspGeometry& g) const;
  // qhull, the surface's torque scale; remembered per grid-index combination for the surface.
  bool ForceClosure(const std::vector<GraspContact>& contacts) const;
  bool ForceClosure(const std::vector<const CandidateEval*>& contacts) const;
  mutable std::map<std::vector<int>, bool> force_closure_;

  HandModel hand_;
  LocalPlannerOptions options_;
  bool links_checked_ = false;
  Rigid3d world_from_palm_;
  const SurfaceSnapshot* surface_ = nullptr;
  double scale_ = 1.0;
  // Normals: given, the snapshot's, or PCL's on demand. PCL normals are kept from one surface of
  // a grid to the next while their neighbourhood stays: none of its points moved and no moved
  // point came inside its bound (InvalidateMovedNormals); the kd-tree is built only when a normal
  // has to be estimated.
  std::vector<Eigen::Vector3d> normal_cache_;
  std::vector<char> normal_known_;
  bool normals_persist_ = false;
  const SurfaceTopology* normals_topology_ = nullptr;
  std::vector<Eigen::Vector3d> previous_positions_;
  std::vector<char> previous_lost_;
  std::vector<std::vector<int>> normal_neighbourhood_;  // grid indices
  std::vector<double> normal_bound2_;
  bool estimator_ready_ = false;
  std::vector<int> estimator_index_;  // grid index -> estimator point (-1: lost)
  std::vector<int> estimator_grid_;   // estimator point -> grid index
  std::vector<Eigen::Vector3d> estimator_points_, estimator_outward_;
  SurfaceNormalEstimator estimator_;
  PointGrid moved_;
  void InvalidateMovedNormals(const SurfaceSnapshot& s);
  void EnsureEstimator();
  PointGrid points_;
  // Whether the palm lies inside the surface found so far (every finger's first link starts
  // there, so no link clears the surface): along the palm's direction from the centre, the grid
  // point whose ray is nearest is found and farther out than the palm. Computed once per palm
  // and surface; palm_depth_ is how far inside (m).
  bool PalmInsideSurface();
  bool palm_inside_known_ = false;
  bool palm_inside_ = false;
  double palm_depth_ = 0.0;
  // Per finger, per grid point: its cached evaluation, an element of pool_ (valid when stamp ==
  // epoch_). A search evaluates a few hundred of the surface's points, so the evaluations live in
  // a small pool reused from one surface to the next (a slot per point would be megabytes to
  // allocate and touch for every new grid size); a deque keeps the references stable.
  std::vector<std::vector<CandidateEval*>> slot_;
  std::vector<std::vector<unsigned>> stamp_;
  std::deque<CandidateEval> pool_;
  std::size_t pool_used_ = 0;
  unsigned epoch_ = 0;
  long long ik_solves_ = 0;
  GraspGeometryEvaluator geometry_;
  std::vector<Eigen::Vector3d> scratch_positions_, scratch_normals_;
};

}  // namespace fvg::internal
