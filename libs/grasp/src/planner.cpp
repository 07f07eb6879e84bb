#include "fvg/grasp/planner.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "fvg/core/error.h"
#include "fvg/core/limits.h"
#include "fvg/core/progress.h"
#include "planner_internal.h"

namespace fvg {
namespace {

constexpr double kDeg = M_PI / 180.0;

double BaseAzimuth(const FingerModel& finger) {
  const Eigen::Vector3d t = finger.palm_from_base.translation;
  if (std::hypot(t.x(), t.y()) > 1e-9) return std::atan2(t.y(), t.x());
  const Eigen::Vector3d x = finger.palm_from_base.rotation * Eigen::Vector3d::UnitX();
  return std::atan2(x.y(), x.x());
}

TargetRecord MakeRecord(const Grasp& grasp, int iteration, int move) {
  TargetRecord r;
  r.snapshot_iteration = iteration;
  r.move = move;
  r.indices = grasp.indices();
  for (const auto& c : grasp.contacts) {
    r.positions.push_back(c.position);
    r.normals.push_back(c.normal);
  }
  r.cei_deg = grasp.geometry.cei_deg;
  r.eegi_deg = grasp.geometry.eegi_deg;
  r.prism_area = grasp.geometry.prism_area;
  r.acceptable = grasp.acceptable;
  return r;
}

}  // namespace

namespace internal {

CandidateEval EvaluateLocal(const FingerModel& finger, const Rigid3d& world_from_palm, int grid_index,
                            const Eigen::Vector3d& position, const Eigen::Vector3d& normal,
                            const Eigen::VectorXd& seed, const LocalPlannerOptions& options) {
  CandidateEval c;
  c.grid_index = grid_index;
  c.position = position;
  c.normal = normal;
  if (position.z() < options.min_contact_height) {
    c.joints = seed;
    c.reason = DiscardReason::kBelowMinHeight;
    return c;
  }
  const IkResult ik = SolveFingerIk(finger, world_from_palm, position, seed, options.ik);
  c.joints = ik.joints;
  c.condition = ik.condition;
  if (ik.status == IkStatus::kNotConverged) { c.reason = DiscardReason::kUnreachable; return c; }
  if (ik.status == IkStatus::kJointLimits) { c.reason = DiscardReason::kJointLimits; return c; }
  const Eigen::MatrixXd jacobian = FingertipJacobian(finger, world_from_palm, ik.joints);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(jacobian);
  const auto& s = svd.singularValues();
  c.sigma_max = s[0];
  c.sigma_min = s[std::min<int>(2, static_cast<int>(s.size()) - 1)];
  if (!(ik.condition <= options.max_finger_condition)) { c.reason = DiscardReason::kFingerCondition; return c; }
  if (options.require_outside_approach) {
    const std::vector<Eigen::Vector3d> skeleton = FingerSkeleton(finger, world_from_palm, ik.joints);
    const Eigen::Vector3d& last_joint = skeleton[skeleton.size() - 2];
    if (!((last_joint - position).dot(normal) > 0.0)) { c.reason = DiscardReason::kApproachSide; return c; }
  }
  c.ok = true;
  return c;
}

// Global kinematic index and quality of a combination whose contacts all passed the local index.
// Returns true when acceptable; otherwise sets *reason. Fills `geometry` and `hand_condition`.
bool EvaluateCombination(const std::vector<const CandidateEval*>& contacts, const LocalPlannerOptions& options,
                         GraspGeometry* geometry, double* hand_condition, DiscardReason* reason) {
  const int n = static_cast<int>(contacts.size());
  const double safety2 = options.safety_distance * options.safety_distance;
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b)
      if ((contacts[a]->position - contacts[b]->position).squaredNorm() < safety2 ||
          contacts[a]->grid_index == contacts[b]->grid_index) {
        *reason = DiscardReason::kSafetyDistance;
        return false;
      }
  double largest = 0.0, smallest = std::numeric_limits<double>::infinity();
  for (const auto* c : contacts) {
    largest = std::max(largest, c->sigma_max);
    smallest = std::min(smallest, c->sigma_min);
  }
  *hand_condition = smallest > 1e-12 ? largest / smallest : std::numeric_limits<double>::infinity();
  if (!(*hand_condition <= options.max_hand_condition)) {
    *reason = DiscardReason::kHandCondition;
    return false;
  }
  std::vector<Eigen::Vector3d> positions(n), normals(n);
  for (int i = 0; i < n; ++i) {
    positions[i] = contacts[i]->position;
    normals[i] = contacts[i]->normal;
  }
  *geometry = EvaluateGraspGeometry(positions, normals);
  if (geometry->degenerate) { *reason = DiscardReason::kDegenerate; return false; }
  if (geometry->cei_deg > options.max_cei_deg) { *reason = DiscardReason::kCei; return false; }
  if (geometry->eegi_deg > options.max_eegi_deg) { *reason = DiscardReason::kEegi; return false; }
  if (!geometry->prism_bounded) { *reason = DiscardReason::kDegenerate; return false; }
  return true;
}

double Score(const GraspGeometry& g, const LocalPlannerOptions& o) {
  if (o.objective == PlannerObjective::kPrismArea) return g.prism_area;
  const double cei = o.max_cei_deg > 0 ? g.cei_deg / o.max_cei_deg : 0.0;
  const double eegi = o.max_eegi_deg > 0 ? g.eegi_deg / o.max_eegi_deg : 0.0;
  return g.prism_area * (1.0 - o.penalty_weight * 0.5 * (cei + eegi));
}

Grasp MakeGrasp(const std::vector<const CandidateEval*>& contacts, const LocalPlannerOptions& options) {
  Grasp grasp;
  for (const auto* c : contacts) {
    GraspContact gc;
    gc.grid_index = c->grid_index;
    gc.position = c->position;
    gc.normal = c->normal;
    gc.joints = c->joints;
    gc.finger_condition = c->condition;
    grasp.contacts.push_back(gc);
  }
  DiscardReason reason = DiscardReason::kLostPoint;
  bool local_ok = true;
  for (const auto* c : contacts) {
    if (!c->ok) { reason = c->reason; local_ok = false; break; }
  }
  if (local_ok) {
    grasp.acceptable = EvaluateCombination(contacts, options, &grasp.geometry, &grasp.hand_condition, &reason);
  } else {
    std::vector<Eigen::Vector3d> positions, normals;
    for (const auto* c : contacts) { positions.push_back(c->position); normals.push_back(c->normal); }
    grasp.geometry = EvaluateGraspGeometry(positions, normals);
  }
  if (!grasp.acceptable) grasp.rejection = ToString(reason);
  grasp.score = Score(grasp.geometry, options);
  return grasp;
}

}  // namespace internal

using namespace internal;

const char* ToString(PlannerObjective objective) {
  return objective == PlannerObjective::kPrismArea ? "area" : "penalized";
}

PlannerObjective ParsePlannerObjective(const std::string& text) {
  if (text == "area") return PlannerObjective::kPrismArea;
  if (text == "penalized") return PlannerObjective::kPenalizedArea;
  throw Error("unknown planner objective \"" + text + "\" (expected area or penalized)");
}

bool LocalPlannerOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) { if (why) *why = m; return false; };
  if (!(penalty_weight >= 0 && penalty_weight <= 1)) return fail("penalty_weight must be in [0, 1]");
  if (!(max_cei_deg >= 0 && max_cei_deg <= 90)) return fail("max_cei_deg must be in [0, 90]");
  if (!(max_eegi_deg >= 0 && max_eegi_deg <= 180)) return fail("max_eegi_deg must be in [0, 180]");
  if (!(safety_distance >= 0)) return fail("safety_distance must be >= 0");
  if (!(max_finger_condition >= 1)) return fail("max_finger_condition must be >= 1");
  if (!(max_hand_condition >= 1)) return fail("max_hand_condition must be >= 1");
  if (restore_rings < 0) return fail("restore_rings must be >= 0");
  if (max_moves_per_snapshot < 1) return fail("max_moves_per_snapshot must be >= 1");
  if (!(min_relative_gain >= 0)) return fail("min_relative_gain must be >= 0");
  std::string sub;
  if (!ik.Check(&sub) || !palm.Check(&sub) || !normals.Check(&sub) || !wrench.Check(&sub)) return fail(sub);
  return true;
}

const char* ToString(PlannerStatus status) {
  switch (status) {
    case PlannerStatus::kNotStarted: return "not_started";
    case PlannerStatus::kRunning: return "running";
    case PlannerStatus::kConverged: return "converged";
    case PlannerStatus::kAllCandidatesDropped: return "all_candidates_dropped";
    case PlannerStatus::kInitialGraspUnreachable: return "initial_grasp_unreachable";
  }
  return "unknown";
}

const char* ToString(DiscardReason reason) {
  switch (reason) {
    case DiscardReason::kLostPoint: return "lost_point";
    case DiscardReason::kUnreachable: return "unreachable";
    case DiscardReason::kJointLimits: return "joint_limits";
    case DiscardReason::kFingerCondition: return "finger_condition";
    case DiscardReason::kApproachSide: return "approach_side";
    case DiscardReason::kBelowMinHeight: return "below_min_height";
    case DiscardReason::kSafetyDistance: return "safety_distance";
    case DiscardReason::kHandCondition: return "hand_condition";
    case DiscardReason::kDegenerate: return "degenerate";
    case DiscardReason::kCei: return "cei";
    case DiscardReason::kEegi: return "eegi";
    case DiscardReason::kCount: break;
  }
  return "unknown";
}

void DiscardCounts::Merge(const DiscardCounts& other) {
  for (std::size_t i = 0; i < by_reason.size(); ++i) by_reason[i] += other.by_reason[i];
  passed += other.passed;
  evaluated += other.evaluated;
}

Json DiscardCounts::ToJson() const {
  Json json = Json::object();
  for (int i = 0; i < static_cast<int>(DiscardReason::kCount); ++i)
    json[ToString(static_cast<DiscardReason>(i))] = by_reason[i];
  json["passed"] = passed;
  json["evaluated"] = evaluated;
  return json;
}

std::vector<int> Grasp::indices() const {
  std::vector<int> out;
  for (const auto& c : contacts) out.push_back(c.grid_index);
  return out;
}

struct LocalGraspPlanner::Impl {
  HandModel hand;
  LocalPlannerOptions options;
  PlannerResult result;
  bool initialized = false;
  bool finished = false;
  Rigid3d world_from_palm;
  Grasp target;
  Grasp last_acceptable;
  bool have_acceptable = false;

  // Per-snapshot state.
  const SurfaceSnapshot* snapshot = nullptr;
  std::vector<int> estimator_index;  // grid index -> estimator point, -1 for lost points
  SurfaceNormalEstimator estimator;
  std::vector<Eigen::Vector3d> normal_cache;
  std::vector<char> normal_known;
  std::vector<std::unordered_map<int, CandidateEval>> candidates;  // per finger, by grid index
  long long ik_solves = 0;

  Impl(HandModel h, LocalPlannerOptions o) : hand(std::move(h)), options(std::move(o)), estimator(options.normals) {}

  Eigen::Vector3d Outward(int gi) const {
    const auto& topo = snapshot->topology;
    if (topo && topo->size() == snapshot->positions.size()) return topo->directions[gi];
    const Eigen::Vector3d d = snapshot->positions[gi] - snapshot->center;
    return d.norm() > 0 ? Eigen::Vector3d(d.normalized()) : Eigen::Vector3d::UnitZ();
  }

  bool Lost(int gi) const {
    return !snapshot->states.empty() && snapshot->states[gi] == PointState::kLost;
  }

  void Prepare(const SurfaceSnapshot& s) {
    const std::size_t n = s.positions.size();
    Require(n >= 3, "planner: a snapshot needs at least 3 points");
    Require(s.states.empty() || s.states.size() == n, "planner: snapshot states do not match its positions");
    Require(s.topology && s.topology->size() == n, "planner: snapshot topology does not match its positions");
    snapshot = &s;
    normal_cache.assign(n, Eigen::Vector3d::Zero());
    normal_known.assign(n, 0);
    candidates.assign(hand.finger_count(), {});
    if (options.use_snapshot_normals && s.normals.size() == n) {
      for (std::size_t i = 0; i < n; ++i) {
        normal_cache[i] = s.normals[i].normalized();
        normal_known[i] = 1;
      }
      return;
    }
    std::vector<Eigen::Vector3d> points, outward;
    estimator_index.assign(n, -1);
    for (std::size_t i = 0; i < n; ++i) {
      if (Lost(static_cast<int>(i))) continue;
      estimator_index[i] = static_cast<int>(points.size());
      points.push_back(s.positions[i]);
      outward.push_back(Outward(static_cast<int>(i)));
    }
    estimator.SetInput(points, outward);
  }

  Eigen::Vector3d Normal(int gi) {
    if (!normal_known[gi]) {
      const int ei = estimator_index[gi];
      normal_cache[gi] = ei >= 0 ? estimator.Normal(ei) : Outward(gi);
      normal_known[gi] = 1;
    }
    return normal_cache[gi];
  }

  const CandidateEval& Candidate(int finger, int gi, const Eigen::VectorXd& seed) {
    auto& cache = candidates[finger];
    auto it = cache.find(gi);
    if (it != cache.end()) return it->second;
    CandidateEval c;
    if (Lost(gi)) {
      c.grid_index = gi;
      c.position = snapshot->positions[gi];
      c.normal = Outward(gi);
      c.joints = seed;
      c.reason = DiscardReason::kLostPoint;
    } else {
      c = EvaluateLocal(hand.fingers[finger], world_from_palm, gi, snapshot->positions[gi], Normal(gi), seed, options);
      ++ik_solves;
    }
    return cache.emplace(gi, std::move(c)).first->second;
  }

  Grasp EvaluateTargetOnSnapshot(const std::vector<int>& indices, const std::vector<Eigen::VectorXd>& seeds) {
    std::vector<const CandidateEval*> contacts;
    for (int f = 0; f < hand.finger_count(); ++f) contacts.push_back(&Candidate(f, indices[f], seeds[f]));
    return MakeGrasp(contacts, options);
  }

  void FillWrench(Grasp* grasp) const {
    std::vector<Eigen::Vector3d> positions, normals;
    for (const auto& c : grasp->contacts) { positions.push_back(c.position); normals.push_back(c.normal); }
    grasp->wrench = EvaluateWrenchQuality(positions, normals, result.center, options.wrench);
  }
};

LocalGraspPlanner::LocalGraspPlanner(HandModel hand, LocalPlannerOptions options) {
  std::string why;
  Require(hand.Check(&why), "planner: hand \"" + hand.name + "\": ", why);
  Require(options.Check(&why), "planner options: ", why);
  // Each move enumerates 9 candidates (a contact and its 8 neighbours) per finger.
  const double combinations = std::pow(9.0, static_cast<double>(hand.fingers.size()));
  Require(limits::kGraspCombinations.Allows(combinations),
          "planner: hand \"" + hand.name + "\" has " + std::to_string(hand.fingers.size()) + " fingers: 9^" +
              std::to_string(hand.fingers.size()) + " = " + limits::kGraspCombinations.Message(combinations));
  impl_ = std::make_unique<Impl>(std::move(hand), std::move(options));
}
LocalGraspPlanner::~LocalGraspPlanner() = default;

bool LocalGraspPlanner::Finished() const { return impl_->finished; }
PlannerStatus LocalGraspPlanner::status() const { return impl_->result.status; }
const PlannerResult& LocalGraspPlanner::Result() const { return impl_->result; }
const HandModel& LocalGraspPlanner::hand() const { return impl_->hand; }
const LocalPlannerOptions& LocalGraspPlanner::options() const { return impl_->options; }

bool LocalGraspPlanner::Initialize(const SurfaceSnapshot& first) {
  Impl& m = *impl_;
  Stopwatch watch;
  m.result = PlannerResult{};
  m.finished = false;
  m.have_acceptable = false;
  m.Prepare(first);
  const Eigen::Vector3d c = first.center;
  m.result.center = c;
  double radius = 0.0;
  int count = 0;
  for (std::size_t i = 0; i < first.positions.size(); ++i) {
    if (m.Lost(static_cast<int>(i))) continue;
    radius += (first.positions[i] - c).norm();
    ++count;
  }
  Require(count >= m.hand.finger_count(), "planner: the first snapshot has too few points");
  radius /= count;

  const double yaw = m.options.initial_azimuth_deg * kDeg;
  const int n = m.hand.finger_count();
  std::vector<Eigen::Vector3d> ideal_positions(n), ideal_normals(n), snapped(n);
  std::vector<int> indices(n, -1);
  for (int f = 0; f < n; ++f) {
    const double azimuth = BaseAzimuth(m.hand.fingers[f]) + yaw;
    ideal_normals[f] = Eigen::Vector3d(std::cos(azimuth), std::sin(azimuth), 0.0);
    ideal_positions[f] = c + radius * ideal_normals[f];
    double best = -2.0;
    for (std::size_t i = 0; i < first.positions.size(); ++i) {
      if (m.Lost(static_cast<int>(i))) continue;
      const double d = m.Outward(static_cast<int>(i)).dot(ideal_normals[f]);
      if (d > best) { best = d; indices[f] = static_cast<int>(i); }
    }
    snapped[f] = first.positions[indices[f]];
  }
  m.result.palm = ChoosePalmPose(m.hand, c, yaw, snapped, m.options.ik, m.options.palm);
  if (!m.result.palm.found) {
    m.result.status = PlannerStatus::kInitialGraspUnreachable;
    m.result.message = m.result.palm.message;
    m.finished = true;
    m.initialized = true;
    return false;
  }
  m.world_from_palm = m.result.palm.world_from_palm;

  // The ideal grasp on the continuous sphere.
  std::vector<CandidateEval> ideal(n);
  std::vector<const CandidateEval*> ideal_ptrs;
  for (int f = 0; f < n; ++f) {
    ideal[f] = EvaluateLocal(m.hand.fingers[f], m.world_from_palm, -1, ideal_positions[f], ideal_normals[f],
                             m.result.palm.finger_solutions[f].joints, m.options);
    ideal[f].grid_index = -1 - f;  // distinct placeholders (no grid point)
    ideal_ptrs.push_back(&ideal[f]);
  }
  m.result.initial_grasp = MakeGrasp(ideal_ptrs, m.options);
  for (auto& contact : m.result.initial_grasp.contacts) contact.grid_index = -1;
  m.FillWrench(&m.result.initial_grasp);

  std::vector<Eigen::VectorXd> seeds;
  for (int f = 0; f < n; ++f) seeds.push_back(m.result.palm.finger_solutions[f].joints);
  m.target = m.EvaluateTargetOnSnapshot(indices, seeds);
  m.FillWrench(&m.target);
  if (m.target.acceptable) { m.last_acceptable = m.target; m.have_acceptable = true; }
  m.result.grasp = m.target;
  m.result.targets.push_back(MakeRecord(m.target, first.iteration, 0));
  m.result.status = PlannerStatus::kRunning;
  m.result.message = "initialised: " + m.result.palm.message;
  m.result.total_time_ms += watch.ElapsedMs();
  m.initialized = true;
  m.snapshot = nullptr;
  return true;
}

PlannerStepResult LocalGraspPlanner::Update(const SurfaceSnapshot& snapshot) {
  Impl& m = *impl_;
  Require(m.initialized, "planner: Update before Initialize");
  PlannerStepResult step;
  step.snapshot_iteration = snapshot.iteration;
  step.snapshot_final = snapshot.final;
  if (m.finished) {
    step.status = m.result.status;
    step.target = m.target;
    return step;
  }
  Stopwatch watch;
  m.Prepare(snapshot);
  m.ik_solves = 0;
  const int n = m.hand.finger_count();

  auto seeds_of = [&](const Grasp& g) {
    std::vector<Eigen::VectorXd> seeds;
    for (const auto& c : g.contacts) seeds.push_back(c.joints);
    return seeds;
  };
  // Move the target virtually onto the new surface (same grid indices).
  m.target = m.EvaluateTargetOnSnapshot(m.target.indices(), seeds_of(m.target));
  m.result.targets.push_back(MakeRecord(m.target, snapshot.iteration, 0));

  bool all_dropped = false;
  const auto& neighbors = snapshot.topology->neighbors;
  auto violation = [&](const GraspGeometry& g) {
    return std::max(0.0, g.cei_deg - m.options.max_cei_deg) / std::max(1e-9, m.options.max_cei_deg) +
           std::max(0.0, g.eegi_deg - m.options.max_eegi_deg) / std::max(1e-9, m.options.max_eegi_deg);
  };
  for (;;) {
    const std::vector<Eigen::VectorXd> seeds = seeds_of(m.target);
    std::vector<std::vector<const CandidateEval*>> lists(n);
    for (int f = 0; f < n; ++f) {
      const int gi = m.target.contacts[f].grid_index;
      lists[f].push_back(&m.Candidate(f, gi, seeds[f]));
      for (int nb : neighbors[gi])
        if (nb >= 0) lists[f].push_back(&m.Candidate(f, nb, seeds[f]));
    }
    // Enumerate every combination (odometer over the n lists).
    std::vector<int> digit(n, 0);
    std::vector<const CandidateEval*> combo(n);
    std::vector<const CandidateEval*> best_combo, least_violating;
    double least_violation = std::numeric_limits<double>::infinity();
    double best_score = -std::numeric_limits<double>::infinity();
    GraspGeometry geometry;
    double hand_condition = 0.0;
    for (;;) {
      DiscardReason reason = DiscardReason::kLostPoint;
      bool local_ok = true;
      for (int f = 0; f < n; ++f) {
        combo[f] = lists[f][digit[f]];
        if (local_ok && !combo[f]->ok) { local_ok = false; reason = combo[f]->reason; }
      }
      if (!local_ok) {
        step.discarded.Add(reason);
      } else if (!EvaluateCombination(combo, m.options, &geometry, &hand_condition, &reason)) {
        step.discarded.Add(reason);
        if (m.options.restore_feasibility && (reason == DiscardReason::kCei || reason == DiscardReason::kEegi)) {
          const double v = violation(geometry);
          if (v < least_violation) { least_violation = v; least_violating = combo; }
        }
      } else {
        step.discarded.AddPassed();
        const double score = Score(geometry, m.options);
        if (score > best_score) {
          best_score = score;
          best_combo = combo;
        }
      }
      int f = 0;
      while (f < n && ++digit[f] == static_cast<int>(lists[f].size())) digit[f++] = 0;
      if (f == n) break;
    }
    if (best_combo.empty()) {
      const bool target_restorable = m.target.rejection == ToString(DiscardReason::kCei) ||
                                     m.target.rejection == ToString(DiscardReason::kEegi);
      if (m.options.restore_feasibility && target_restorable && step.moves < m.options.max_moves_per_snapshot &&
          !(least_violation < violation(m.target.geometry) - 1e-12)) {
        // Plateau: move one finger at a time within restore_rings rings.
        const std::vector<int> current = m.target.indices();
        std::vector<const CandidateEval*> base(n);
        for (int f = 0; f < n; ++f) base[f] = &m.Candidate(f, current[f], seeds[f]);
        double best_passing = -std::numeric_limits<double>::infinity();
        std::vector<const CandidateEval*> passing;
        for (int f = 0; f < n; ++f) {
          std::vector<int> region = {current[f]};
          std::size_t begin = 0;
          for (int r = 0; r < m.options.restore_rings; ++r) {
            const std::size_t end = region.size();
            for (std::size_t k = begin; k < end; ++k)
              for (int nb : neighbors[region[k]])
                if (nb >= 0 && std::find(region.begin(), region.end(), nb) == region.end()) region.push_back(nb);
            begin = end;
          }
          for (int gi : region) {
            std::vector<const CandidateEval*> trial = base;
            trial[f] = &m.Candidate(f, gi, seeds[f]);
            if (!trial[f]->ok) {
              step.discarded.Add(trial[f]->reason);  // restoration trials are counted too
              continue;
            }
            DiscardReason reason = DiscardReason::kLostPoint;
            if (EvaluateCombination(trial, m.options, &geometry, &hand_condition, &reason)) {
              step.discarded.AddPassed();
              const double score = Score(geometry, m.options);
              if (score > best_passing) { best_passing = score; passing = trial; }
            } else {
              step.discarded.Add(reason);
            }
            if (reason == DiscardReason::kCei || reason == DiscardReason::kEegi) {
              const double v = violation(geometry);
              if (v < least_violation) { least_violation = v; least_violating = trial; }
            }
          }
        }
        if (!passing.empty()) least_violating = passing, least_violation = 0.0;
      }
      if (m.options.restore_feasibility && !least_violating.empty() && target_restorable &&
          least_violation < violation(m.target.geometry) - 1e-12 && step.moves < m.options.max_moves_per_snapshot) {
        m.target = MakeGrasp(least_violating, m.options);  // one step toward the feasible set
        ++step.moves;
        ++step.restorations;
        step.target_changed = true;
        m.result.targets.push_back(MakeRecord(m.target, snapshot.iteration, step.moves));
        continue;
      }
      all_dropped = true;
      break;
    }
    const bool beats = !m.target.acceptable || best_score > m.target.score * (1.0 + m.options.min_relative_gain);
    if (!beats) break;  // local optimum on this surface
    m.target = MakeGrasp(best_combo, m.options);
    ++step.moves;
    step.target_changed = true;
    m.result.targets.push_back(MakeRecord(m.target, snapshot.iteration, step.moves));
    if (step.moves >= m.options.max_moves_per_snapshot) break;
  }

  m.FillWrench(&m.target);
  if (m.target.acceptable) {
    m.last_acceptable = m.target;
    m.have_acceptable = true;
  }
  m.result.snapshots += 1;
  m.result.moves += step.moves;
  m.result.ik_solves += m.ik_solves;
  m.result.discarded.Merge(step.discarded);
  if (all_dropped && (m.options.stop_when_all_dropped || snapshot.final)) {
    m.finished = true;
    m.result.status = PlannerStatus::kAllCandidatesDropped;
    m.result.grasp = m.have_acceptable ? m.last_acceptable : m.target;
    m.result.message = "every candidate combination around the target was dropped at snapshot " +
                       std::to_string(snapshot.iteration) +
                       (m.have_acceptable ? "; reporting the last acceptable target" : "; no acceptable grasp was ever found");
  } else if (snapshot.final) {
    m.finished = true;
    m.result.status = PlannerStatus::kConverged;
    m.result.grasp = m.target;
    m.result.message = "reconstruction ended and the target no longer changes";
  } else {
    m.result.status = PlannerStatus::kRunning;
    m.result.grasp = m.target;
  }
  step.status = m.result.status;
  step.target = m.target;
  step.ik_solves = m.ik_solves;
  step.time_ms = watch.ElapsedMs();
  m.result.step_time_ms.push_back(step.time_ms);
  m.result.total_time_ms += step.time_ms;
  m.snapshot = nullptr;
  return step;
}

const PlannerResult& RunPlannerOnChannel(LocalGraspPlanner& planner, const SnapshotChannel& channel) {
  int last_iteration = std::numeric_limits<int>::min();
  if (planner.status() == PlannerStatus::kNotStarted) {
    const auto first = channel.WaitNewerThan(last_iteration);
    planner.Initialize(*first);
  }
  while (!planner.Finished()) {
    const auto snapshot = channel.WaitNewerThan(last_iteration);
    if (snapshot->iteration <= last_iteration && !snapshot->final) continue;
    last_iteration = snapshot->iteration;
    planner.Update(*snapshot);
    if (snapshot->final) break;
  }
  return planner.Result();
}

Grasp EvaluateGraspOnSurface(const HandModel& hand, const Rigid3d& world_from_palm,
                             const std::vector<Eigen::Vector3d>& positions,
                             const std::vector<Eigen::Vector3d>& normals, const std::vector<int>& indices,
                             const LocalPlannerOptions& options, DiscardReason* reason) {
  Require(static_cast<int>(indices.size()) == hand.finger_count(), "EvaluateGraspOnSurface: one contact per finger");
  std::vector<CandidateEval> evals;
  for (int f = 0; f < hand.finger_count(); ++f) {
    const int gi = indices[f];
    evals.push_back(EvaluateLocal(hand.fingers[f], world_from_palm, gi, positions[gi], normals[gi],
                                  hand.fingers[f].rest, options));
  }
  std::vector<const CandidateEval*> ptrs;
  for (const auto& e : evals) ptrs.push_back(&e);
  Grasp grasp = MakeGrasp(ptrs, options);
  if (reason) {
    *reason = DiscardReason::kCount;
    for (int i = 0; i < static_cast<int>(DiscardReason::kCount); ++i)
      if (grasp.rejection == ToString(static_cast<DiscardReason>(i))) *reason = static_cast<DiscardReason>(i);
  }
  return grasp;
}

Json GraspToJson(const Grasp& grasp, const HandModel& hand) {
  Json contacts = Json::array();
  for (std::size_t i = 0; i < grasp.contacts.size(); ++i) {
    const auto& c = grasp.contacts[i];
    Json joints = Json::array(), joints_deg = Json::array();
    for (int k = 0; k < c.joints.size(); ++k) {
      joints.push_back(c.joints[k]);
      joints_deg.push_back(c.joints[k] / kDeg);
    }
    contacts.push_back({{"finger", i < hand.fingers.size() ? hand.fingers[i].name : std::to_string(i)},
                        {"grid_index", c.grid_index},
                        {"position", ToJson(c.position)},
                        {"normal", ToJson(c.normal)},
                        {"joints", joints},
                        {"joints_deg", joints_deg},
                        {"finger_condition", std::isfinite(c.finger_condition) ? Json(c.finger_condition) : Json(nullptr)}});
  }
  Json prism = Json::array();
  for (const auto& v : grasp.geometry.prism_vertices) prism.push_back(ToJson(v));
  auto finite = [](double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); };
  return {{"contacts", contacts},
          {"acceptable", grasp.acceptable},
          {"rejection", grasp.rejection},
          {"degenerate", grasp.geometry.degenerate},
          {"cei_deg", grasp.geometry.cei_deg},
          {"eegi_deg", grasp.geometry.eegi_deg},
          {"prism_area", grasp.geometry.prism_area},
          {"prism_bounded", grasp.geometry.prism_bounded},
          {"prism_vertices", prism},
          {"grip_plane_normal", ToJson(grasp.geometry.plane_normal)},
          {"hand_condition", finite(grasp.hand_condition)},
          {"epsilon_l1", grasp.wrench.epsilon_l1},
          {"force_closure", grasp.wrench.force_closure}};
}

Json PlannerResultToJson(const PlannerResult& result, const HandModel& hand) {
  Json json = GraspToJson(result.grasp, hand);
  json["status"] = ToString(result.status);
  json["message"] = result.message;
  json["hand"] = hand.name;
  json["palm"] = {{"world_from_palm", ToJson(result.palm.world_from_palm)},
                  {"height_above_center", result.palm.height},
                  {"worst_finger_condition", std::isfinite(result.palm.worst_condition) ? Json(result.palm.worst_condition) : Json(nullptr)}};
  json["center"] = ToJson(result.center);
  json["initial_grasp"] = GraspToJson(result.initial_grasp, hand);
  json["discarded"] = result.discarded.ToJson();
  json["snapshots"] = result.snapshots;
  json["moves"] = result.moves;
  json["targets"] = static_cast<long long>(result.targets.size());
  json["ik_solves"] = result.ik_solves;
  json["planning_time_ms"] = result.total_time_ms;
  return json;
}

}  // namespace fvg
