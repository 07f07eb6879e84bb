#include "fvg/grasp/planner.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <limits>

#include "fvg/core/error.h"
#include "fvg/core/limits.h"
#include "fvg/core/progress.h"
#include "neighbour_search.h"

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

std::vector<Eigen::VectorXd> SeedsOf(const Grasp& g) {
  std::vector<Eigen::VectorXd> seeds;
  for (const auto& c : g.contacts) seeds.push_back(c.joints);
  return seeds;
}

}  // namespace

const char* ToString(PlannerObjective objective) {
  switch (objective) {
    case PlannerObjective::kLexicographic: return "lexicographic";
    case PlannerObjective::kPaperArea: return "paper-area";
    case PlannerObjective::kPenalized: return "penalized";
  }
  return "unknown";
}

const char* ToString(GraspSource source) {
  switch (source) {
    case GraspSource::kLocal: return "local";
    case GraspSource::kRestartedFromGlobal: return "restarted_from_global";
  }
  return "unknown";
}

std::vector<std::string> PlannerObjectiveNames() { return {"lexicographic", "paper-area", "penalized"}; }

PlannerObjective ParsePlannerObjective(const std::string& text) {
  for (PlannerObjective o : {PlannerObjective::kLexicographic, PlannerObjective::kPaperArea, PlannerObjective::kPenalized})
    if (text == ToString(o)) return o;
  throw Error("unknown planner objective \"" + text + "\" (expected lexicographic, paper-area or penalized)");
}

bool LocalPlannerOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) { if (why) *why = m; return false; };
  if (!(lexicographic_margin >= 0)) return fail("lexicographic_margin must be >= 0");
  if (!(penalty_weight >= 0 && penalty_weight <= 1)) return fail("penalty_weight must be in [0, 1]");
  if (!(max_cei_deg >= 0 && max_cei_deg <= 90)) return fail("max_cei_deg must be in [0, 90]");
  if (!(max_eegi_deg >= 0 && max_eegi_deg <= 180)) return fail("max_eegi_deg must be in [0, 180]");
  if (!(safety_distance > 0)) return fail("safety_distance must be > 0 (two fingers on one point otherwise pass)");
  if (!(max_finger_condition >= 1)) return fail("max_finger_condition must be >= 1");
  if (!(max_hand_condition >= 1)) return fail("max_hand_condition must be >= 1");
  if (restore_rings < 0) return fail("restore_rings must be >= 0");
  if (max_moves_per_snapshot < 1) return fail("max_moves_per_snapshot must be >= 1");
  if (!(min_relative_gain >= 0)) return fail("min_relative_gain must be >= 0");
  if (!(max_combinations_per_move == 0 || max_combinations_per_move >= 1))
    return fail("max_combinations_per_move must be 0 (fvg's limit) or >= 1");
  std::string sub;
  if (!ik.Check(&sub) || !palm.Check(&sub) || !normals.Check(&sub) || !wrench.Check(&sub)) return fail(sub);
  return true;
}

void LocalPlannerOptions::ApplyPaperRule() {
  objective = PlannerObjective::kPaperArea;
  restore_feasibility = false;
  require_outside_approach = false;
  check_link_collisions = false;
}

LocalPlannerOptions LocalPlannerOptions::Paper() {
  LocalPlannerOptions o;
  o.ApplyPaperRule();
  return o;
}

double ForceDeviation(const GraspGeometry& g, const LocalPlannerOptions& o) {
  const double cei = o.max_cei_deg > 0 ? g.cei_deg / o.max_cei_deg : 0.0;
  const double eegi = o.max_eegi_deg > 0 ? g.eegi_deg / o.max_eegi_deg : 0.0;
  return 0.5 * (cei + eegi);
}

double NormalizedPrismArea(double prism_area, double torque_scale) {
  return torque_scale > 0.0 ? prism_area / (3.0 * std::sqrt(3.0) * torque_scale * torque_scale) : 0.0;
}

double ObjectiveScore(const GraspGeometry& g, const LocalPlannerOptions& o, double torque_scale) {
  switch (o.objective) {
    case PlannerObjective::kPaperArea: return g.prism_area;
    case PlannerObjective::kLexicographic:
      return o.lexicographic_margin * NormalizedPrismArea(g.prism_area, torque_scale) - ForceDeviation(g, o);
    case PlannerObjective::kPenalized: {
      const double cei = o.max_cei_deg > 0 ? g.cei_deg / o.max_cei_deg : 0.0;
      const double eegi = o.max_eegi_deg > 0 ? g.eegi_deg / o.max_eegi_deg : 0.0;
      return g.prism_area * (1.0 - o.penalty_weight * 0.5 * (cei + eegi));
    }
  }
  return g.prism_area;
}

double ObjectTorqueScale(const SurfaceSnapshot& surface) {
  double scale = 0.0;
  for (std::size_t i = 0; i < surface.positions.size(); ++i) {
    if (!surface.states.empty() && surface.states[i] == PointState::kLost) continue;
    scale = std::max(scale, (surface.positions[i] - surface.center).norm());
  }
  return scale;
}

WrenchQualityOptions ScaledWrenchOptions(const WrenchQualityOptions& options, const SurfaceSnapshot& surface) {
  WrenchQualityOptions scaled = options;
  if (!(scaled.torque_scale > 0.0)) scaled.torque_scale = ObjectTorqueScale(surface);
  Require(scaled.torque_scale > 0.0, "wrench quality: every surface point is at the centre (no torque scale)");
  return scaled;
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

std::vector<int> Grasp::indices() const {
  std::vector<int> out;
  for (const auto& c : contacts) out.push_back(c.grid_index);
  return out;
}

std::string Grasp::RejectionName() const { return rejection ? ToString(*rejection) : ""; }

namespace {

void FillWrench(Grasp* grasp, const SurfaceSnapshot& surface, const WrenchQualityOptions& options,
                bool concurrent_hulls = false) {
  grasp->wrench = WrenchQuality{};
  grasp->wrench.torque_scale = options.torque_scale;
  std::vector<Eigen::Vector3d> positions, normals;
  for (const auto& c : grasp->contacts) {
    if (c.lost) {
      grasp->wrench.message = "a contact is on a lost grid point (no surface there)";
      return;
    }
    positions.push_back(c.position);
    normals.push_back(c.normal);
  }
  grasp->wrench = EvaluateWrenchQuality(positions, normals, surface.center, options, concurrent_hulls);
}

// Mean distance between grid neighbours that are both usable, over the first 4000 such pairs
// (0 when there is none).
double MeanGridSpacing(const SurfaceSnapshot& surface, const internal::NeighbourSearch& search) {
  double spacing = 0.0;
  int pairs = 0;
  for (std::size_t i = 0; i < surface.positions.size() && pairs < 4000; ++i) {
    if (search.Lost(static_cast<int>(i))) continue;
    for (int nb : surface.topology->neighbors[i])
      if (nb >= 0 && !search.Lost(nb)) spacing += (surface.positions[nb] - surface.positions[i]).norm(), ++pairs;
  }
  return pairs > 0 ? spacing / pairs : 0.0;
}

double CombinationsPerMove(const HandModel& hand) { return std::pow(9.0, hand.finger_count()); }

// ChoosePalmPose's test of a palm: finger f's contact at grid point indices[f] (at positions[f])
// passes every contact criterion with that palm and the IK solution found for it.
PalmContactTest ContactCriteriaTest(internal::NeighbourSearch& search, const std::vector<int>& indices,
                                    const std::vector<Eigen::Vector3d>& positions) {
  return [&search, &indices, &positions](int f, const Rigid3d& palm, const IkResult& solution) {
    search.SetPalm(palm);
    return search.EvaluateContact(f, indices[f], positions[f], search.Normal(indices[f]), solution.joints).ok;
  };
}

}  // namespace

struct LocalGraspPlanner::Impl {
  HandModel hand;
  LocalPlannerOptions options;
  internal::NeighbourSearch search;
  PlannerResult result;
  bool initialized = false;
  bool finished = false;
  bool search_ended = false;
  Grasp target;
  // The last target that passed every criterion: its contacts and joints.
  std::vector<int> acceptable_indices;
  std::vector<Eigen::VectorXd> acceptable_seeds;

  Impl(HandModel h, LocalPlannerOptions o) : hand(std::move(h)), options(std::move(o)), search(hand, options) {}

  void Score(Grasp* grasp, const SurfaceSnapshot& s) {
    const WrenchQualityOptions wrench = ScaledWrenchOptions(options.wrench, s);
    result.torque_scale = wrench.torque_scale;
    // On the final surface nothing else runs: both hulls at once.
    FillWrench(grasp, s, wrench, s.final);
  }
};

LocalGraspPlanner::LocalGraspPlanner(HandModel hand, LocalPlannerOptions options) {
  std::string why;
  Require(hand.Check(&why), "planner: hand \"" + hand.name + "\": ", why);
  Require(options.Check(&why), "planner options: ", why);
  // Each move enumerates 9 candidates (a contact and its 8 neighbours) per finger: one bound, the
  // option when set, else fvg's limit (FVG_MAX_GRASP_COMBINATIONS).
  const double combinations = CombinationsPerMove(hand);
  const std::string fingers = "planner: hand \"" + hand.name + "\" has " + std::to_string(hand.finger_count()) +
                              " fingers: 9^" + std::to_string(hand.finger_count()) + " = ";
  if (options.max_combinations_per_move > 0)
    Require(combinations <= options.max_combinations_per_move,
            fingers + std::to_string(static_cast<long long>(combinations)) +
                " candidate combinations per planner move, more than max_combinations_per_move = " +
                std::to_string(static_cast<long long>(options.max_combinations_per_move)) +
                " (use a hand with fewer fingers or raise the bound)");
  else
    Require(limits::kGraspCombinations.Allows(combinations),
            fingers + limits::kGraspCombinations.Message(combinations) +
                "; or set max_combinations_per_move (fvg-plan --max-combinations)");
  impl_ = std::make_unique<Impl>(std::move(hand), std::move(options));
}
LocalGraspPlanner::~LocalGraspPlanner() = default;

bool LocalGraspPlanner::Finished() const { return impl_->finished; }
bool LocalGraspPlanner::SearchEnded() const { return impl_->finished || impl_->search_ended; }
PlannerStatus LocalGraspPlanner::status() const { return impl_->result.status; }
const PlannerResult& LocalGraspPlanner::Result() const { return impl_->result; }
const HandModel& LocalGraspPlanner::hand() const { return impl_->hand; }
const LocalPlannerOptions& LocalGraspPlanner::options() const { return impl_->options; }

bool LocalGraspPlanner::Initialize(const SurfaceSnapshot& first) {
  Impl& m = *impl_;
  Stopwatch watch;
  m.result = PlannerResult{};
  m.finished = false;
  m.search_ended = false;
  m.acceptable_indices.clear();
  m.acceptable_seeds.clear();
  m.search.SetSurface(first);
  const Eigen::Vector3d c = first.center;
  m.result.center = c;
  double radius = 0.0;
  int count = 0;
  for (std::size_t i = 0; i < first.positions.size(); ++i) {
    if (m.search.Lost(static_cast<int>(i))) continue;
    radius += (first.positions[i] - c).norm();
    ++count;
  }
  Require(count >= m.hand.finger_count(), "planner: the first snapshot has too few points");
  radius /= count;

  const double yaw = m.options.initial_azimuth_deg * kDeg;
  const int n = m.hand.finger_count();
  // The paper's plane through c, raised when c is lower than the table clearance plus about a
  // ring of grid spacing (a flat object: its target and ring would start under the clearance).
  double plane_offset = 0.0;
  if (std::isfinite(m.options.min_contact_height)) {
    const double spacing = MeanGridSpacing(first, m.search);
    const double lowest = m.options.min_contact_height + 1.5 * spacing;
    if (c.z() < lowest) plane_offset = std::min(lowest - c.z(), 0.8 * radius);
  }
  const double ring = std::sqrt(radius * radius - plane_offset * plane_offset);
  std::vector<Eigen::Vector3d> ideal_positions(n), ideal_normals(n), snapped(n);
  std::vector<int> indices(n, -1);
  for (int f = 0; f < n; ++f) {
    const double azimuth = BaseAzimuth(m.hand.fingers[f]) + yaw;
    ideal_normals[f] = Eigen::Vector3d(ring * std::cos(azimuth), ring * std::sin(azimuth), plane_offset) / radius;
    ideal_positions[f] = c + radius * ideal_normals[f];
    double best = -2.0;
    for (std::size_t i = 0; i < first.positions.size(); ++i) {
      if (m.search.Lost(static_cast<int>(i))) continue;
      const double d = m.search.Outward(static_cast<int>(i)).dot(ideal_normals[f]);
      if (d > best) { best = d; indices[f] = static_cast<int>(i); }
    }
    snapped[f] = first.positions[indices[f]];
  }
  // The palm pose: every finger reaches its contact, preferably passing every contact criterion
  // there (approach side, links clear of the sphere).
  m.result.palm = ChoosePalmPose(m.hand, c, yaw, snapped, m.options.ik, m.options.palm,
                                 ContactCriteriaTest(m.search, indices, snapped));
  if (!m.result.palm.found) {
    m.result.status = PlannerStatus::kInitialGraspUnreachable;
    m.result.message = m.result.palm.message;
    m.finished = true;
    m.search_ended = true;
    m.initialized = true;
    return false;
  }
  m.search.SetPalm(m.result.palm.world_from_palm);

  // The ideal grasp on the continuous sphere.
  std::vector<internal::CandidateEval> ideal(n);
  std::vector<const internal::CandidateEval*> ideal_ptrs;
  for (int f = 0; f < n; ++f) {
    ideal[f] = m.search.EvaluateContact(f, -1 - f, ideal_positions[f], ideal_normals[f],
                                        m.result.palm.finger_solutions[f].joints);
    ideal[f].grid_index = -1 - f;  // distinct placeholders (no grid point)
    ideal_ptrs.push_back(&ideal[f]);
  }
  m.result.initial_grasp = m.search.MakeGrasp(ideal_ptrs);
  for (auto& contact : m.result.initial_grasp.contacts) contact.grid_index = -1;
  m.Score(&m.result.initial_grasp, first);

  std::vector<Eigen::VectorXd> seeds;
  for (int f = 0; f < n; ++f) seeds.push_back(m.result.palm.finger_solutions[f].joints);
  m.target = m.search.EvaluateIndices(indices, seeds);
  if (m.target.acceptable) {
    m.acceptable_indices = m.target.indices();
    m.acceptable_seeds = SeedsOf(m.target);
    m.result.last_acceptable_iteration = first.iteration;
  }
  m.result.grasp = m.target;
  m.result.targets.push_back(MakeRecord(m.target, first.iteration, 0));
  m.result.status = PlannerStatus::kRunning;
  m.result.message = "initialised: " + m.result.palm.message;
  m.result.total_time_ms += watch.ElapsedMs();
  m.initialized = true;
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
  m.search.SetSurface(snapshot);
  m.search.ResetIkSolves();

  if (m.search_ended) {
    // Every candidate was dropped earlier: no more search, but the held grasp is re-scored on
    // every newer surface, so that what is reported belongs to the newest (finally the last) one.
    const std::vector<int> indices = m.target.indices();
    m.target = m.search.EvaluateIndices(indices, SeedsOf(m.target));
    m.result.targets.push_back(MakeRecord(m.target, snapshot.iteration, 0));
  } else {
    // Move the target virtually onto the new surface (same grid indices), then climb.
    m.target = m.search.EvaluateIndices(m.target.indices(), SeedsOf(m.target));
    m.result.targets.push_back(MakeRecord(m.target, snapshot.iteration, 0));
    int move = 0;
    internal::NeighbourSearch::ClimbResult climb =
        m.search.Climb(m.target, true, snapshot.final, &step.discarded, [&](const Grasp& g) {
          m.result.targets.push_back(MakeRecord(g, snapshot.iteration, ++move));
        });
    m.target = std::move(climb.grasp);
    step.moves = climb.moves;
    step.restorations = climb.restorations;
    step.target_changed = climb.moves > 0;
    if (m.target.acceptable) {
      m.acceptable_indices = m.target.indices();
      m.acceptable_seeds = SeedsOf(m.target);
      m.result.last_acceptable_iteration = snapshot.iteration;
    }
    if (climb.all_dropped && (m.options.stop_when_all_dropped || snapshot.final)) {
      m.search_ended = true;
      m.result.dropped_at_iteration = snapshot.iteration;
      // Hold the last acceptable target, scored on this surface (not on the one it passed on).
      if (!m.acceptable_indices.empty() && m.acceptable_indices != m.target.indices()) {
        m.target = m.search.EvaluateIndices(m.acceptable_indices, m.acceptable_seeds);
        m.result.targets.push_back(MakeRecord(m.target, snapshot.iteration, ++move));
      }
    }
  }
  // Epsilon (qhull, ~2 ms) only for what is reported: the grasp the search ended with.
  if (snapshot.final || m.search_ended) m.Score(&m.target, snapshot);
  m.result.grasp = m.target;
  m.result.snapshots += 1;
  m.result.moves += step.moves;
  m.result.ik_solves += m.search.ik_solves();
  m.result.discarded.Merge(step.discarded);
  if (m.search_ended) {
    m.result.status = PlannerStatus::kAllCandidatesDropped;
    const bool ever = m.result.last_acceptable_iteration >= 0;
    std::string held = ever ? "the last acceptable target (it passed on snapshot " +
                                  std::to_string(m.result.last_acceptable_iteration) + ")"
                            : "the last target (no acceptable grasp was ever found)";
    const std::string verdict = m.target.acceptable ? "passes every criterion"
                                                    : "fails " + m.target.RejectionName();
    m.result.message = "every candidate combination around the target was dropped at snapshot " +
                       std::to_string(m.result.dropped_at_iteration) + "; " + held + ", scored on " +
                       (snapshot.final ? "the final surface" : "snapshot " + std::to_string(snapshot.iteration)) +
                       ", " + verdict;
    if (snapshot.final) m.finished = true;
  } else if (snapshot.final) {
    m.finished = true;
    m.result.status = PlannerStatus::kConverged;
    m.result.message = "reconstruction ended and the target no longer changes";
  } else {
    m.result.status = PlannerStatus::kRunning;
  }
  step.status = m.result.status;
  step.target = m.target;
  step.ik_solves = m.search.ik_solves();
  step.time_ms = watch.ElapsedMs();
  m.result.step_time_ms.push_back(step.time_ms);
  m.result.total_time_ms += step.time_ms;
  return step;
}

bool LocalGraspPlanner::RestartOnFinalSurface(const SurfaceSnapshot& final_surface, const Grasp* start,
                                              const PalmSearchResult* palm) {
  Impl& m = *impl_;
  Require(m.finished && m.result.status != PlannerStatus::kInitialGraspUnreachable,
          "planner: a restart needs a planner that finished on a final surface");
  Require(final_surface.final && final_surface.iteration == m.result.grasp.snapshot_iteration,
          "planner: a restart must run on the final surface the planner finished on");
  Require(!GraspHolds(m.result.grasp), "planner: the reported grasp is acceptable and force closure; there is nothing to restart");
  Require(!start || static_cast<int>(start->contacts.size()) == m.hand.finger_count(),
          "planner: the restart's start grasp needs one contact per finger");
  Stopwatch watch;
  RestartRecord record;
  record.reason = "the local grasp " + WhyNotHolding(m.result.grasp) + " on the final surface (" +
                  ToString(m.result.status) + ")";
  record.local_grasp = m.result.grasp;
  if (!start) {
    m.result.message += "; no acceptable grasp to restart from on the final surface";
    m.result.restart = std::move(record);
    return false;
  }
  Require(!palm || palm->found, "planner: the restart's palm was not found");
  record.start = start->indices();
  record.local_palm = m.result.palm.world_from_palm;
  record.palm_rechosen = palm != nullptr;
  m.search.SetSurface(final_surface);
  if (palm) m.search.SetPalm(palm->world_from_palm);
  m.search.ResetIkSolves();
  Grasp from = m.search.EvaluateIndices(record.start, SeedsOf(*start));
  const int iteration = final_surface.iteration;
  int move = m.result.targets.empty() ? 0 : m.result.targets.back().move;
  std::vector<TargetRecord> records{MakeRecord(from, iteration, ++move)};
  DiscardCounts discarded;
  internal::NeighbourSearch::ClimbResult climb =
      m.search.Climb(std::move(from), true, true, &discarded,
                     [&](const Grasp& g) { records.push_back(MakeRecord(g, iteration, ++move)); });
  record.moves = climb.moves;
  m.Score(&climb.grasp, final_surface);
  record.found = GraspHolds(climb.grasp);
  // Counted apart from the steps' totals (those sum the lock-step search's steps).
  record.ik_solves = m.search.ik_solves();
  record.discarded = discarded;
  if (record.found) {
    if (palm) m.result.palm = *palm;
    m.target = std::move(climb.grasp);
    m.result.grasp = m.target;
    m.result.source = GraspSource::kRestartedFromGlobal;
    for (auto& r : records) m.result.targets.push_back(std::move(r));
    m.result.message += "; restarted on the final surface from the global search's best grasp (" +
                        std::to_string(climb.moves) + " moves" +
                        (palm ? ", palm chosen for the final surface" : "") +
                        "): passes every criterion, force closure with the normal error margin";
  } else {
    if (palm) m.search.SetPalm(record.local_palm);
    m.result.message += "; a restart on the final surface from the global search's best grasp found no "
                        "grasp that holds (it " + WhyNotHolding(climb.grasp) + ")";
  }
  record.time_ms = watch.ElapsedMs();
  m.result.total_time_ms += record.time_ms;
  m.result.restart = std::move(record);
  return m.result.restart->found;
}

bool GraspHolds(const Grasp& grasp) { return grasp.acceptable && grasp.wrench.robust_force_closure; }

std::string WhyNotHolding(const Grasp& grasp) {
  if (!grasp.acceptable) return "fails " + grasp.RejectionName();
  if (!grasp.wrench.force_closure) return "is not force closure";
  if (!grasp.wrench.robust_force_closure) {
    std::ostringstream s;
    s << "is force closure, but not with the normal error margin of " << grasp.wrench.normal_margin_deg << " deg";
    return s.str();
  }
  return "holds";
}

PalmSearchResult ChoosePalmForSurface(const HandModel& hand, const SurfaceSnapshot& surface,
                                      const LocalPlannerOptions& options, std::vector<int>* contact_indices) {
  internal::NeighbourSearch search(hand, options);
  search.SetSurface(surface);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  std::vector<int> usable;
  for (std::size_t i = 0; i < surface.positions.size(); ++i) {
    if (search.Lost(static_cast<int>(i))) continue;
    usable.push_back(static_cast<int>(i));
    lo = lo.cwiseMin(surface.positions[i]);
    hi = hi.cwiseMax(surface.positions[i]);
  }
  PalmSearchResult best;
  const int n = hand.finger_count();
  if (static_cast<int>(usable.size()) < n) {
    best.message = "the surface has fewer usable points than the hand has fingers";
    return best;
  }
  // The band around a plane: a few grid spacings, so that every side has candidates.
  double spacing = MeanGridSpacing(surface, search);
  if (!(spacing > 0.0)) spacing = 0.01 * (hi - lo).norm();
  const double band = 2.0 * spacing;
  const double lowest = std::isfinite(options.min_contact_height) ? options.min_contact_height + band : lo.z();
  const double yaw = options.initial_azimuth_deg * kDeg;

  // Candidate planes over the box's height, each with every finger's best-aligned contact; the
  // planes whose contact normals are the most horizontal along the fingers' azimuths come first
  // (the grip the paper's initial grasp has on the sphere: normals in the plane, 120 deg apart).
  struct Plane {
    double z = 0.0, alignment = 0.0;
    std::vector<int> indices;
  };
  std::vector<Plane> planes;
  for (int k = 1; k <= 9; ++k) {
    Plane plane;
    plane.z = lo.z() + 0.1 * k * (hi.z() - lo.z());
    if (plane.z < lowest) continue;
    plane.indices.assign(n, -1);
    std::vector<double> alignment(n, -2.0);
    for (int i : usable) {
      if (std::abs(surface.positions[i].z() - plane.z) > band) continue;
      const Eigen::Vector3d normal = search.Normal(i);
      for (int f = 0; f < n; ++f) {
        const double azimuth = BaseAzimuth(hand.fingers[f]) + yaw;
        const double d = normal.dot(Eigen::Vector3d(std::cos(azimuth), std::sin(azimuth), 0.0));
        if (d > alignment[f]) alignment[f] = d, plane.indices[f] = i;
      }
    }
    if (std::find(plane.indices.begin(), plane.indices.end(), -1) != plane.indices.end()) continue;
    for (double a : alignment) plane.alignment += a / n;
    planes.push_back(std::move(plane));
  }
  std::stable_sort(planes.begin(), planes.end(),
                   [](const Plane& a, const Plane& b) { return a.alignment > b.alignment; });
  std::vector<int> best_indices;
  for (const Plane& plane : planes) {
    std::vector<Eigen::Vector3d> contacts(n);
    for (int f = 0; f < n; ++f) contacts[f] = surface.positions[plane.indices[f]];
    const Eigen::Vector3d center(0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()), plane.z);
    PalmSearchResult r = ChoosePalmPose(hand, center, yaw, contacts, options.ik, options.palm,
                                        ContactCriteriaTest(search, plane.indices, contacts));
    if (r.found && (r.accepted || !best.found)) {
      best = std::move(r);
      best_indices = plane.indices;
      if (best.accepted) break;
    }
  }
  if (!best.found)
    best.message = planes.empty() ? "no plane across the surface has a contact for every finger"
                                  : "no palm pose reaches a grasp on the surface at any of " +
                                        std::to_string(planes.size()) + " heights";
  if (contact_indices) *contact_indices = best_indices;
  return best;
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

Grasp EvaluateGraspOnSurface(const HandModel& hand, const Rigid3d& world_from_palm, const SurfaceSnapshot& surface,
                             const std::vector<Eigen::Vector3d>& normals, const std::vector<int>& indices,
                             const LocalPlannerOptions& options) {
  Require(static_cast<int>(indices.size()) == hand.finger_count(), "EvaluateGraspOnSurface: one contact per finger");
  for (int gi : indices)
    Require(gi >= 0 && static_cast<std::size_t>(gi) < surface.positions.size(),
            "EvaluateGraspOnSurface: contact index out of range");
  internal::NeighbourSearch search(hand, options);
  search.SetPalm(world_from_palm);
  search.SetSurface(surface, &normals);
  std::vector<Eigen::VectorXd> seeds;
  for (const auto& f : hand.fingers) seeds.push_back(f.rest);
  Grasp grasp = search.EvaluateIndices(indices, seeds);
  FillWrench(&grasp, surface, ScaledWrenchOptions(options.wrench, surface));
  return grasp;
}

}  // namespace fvg
