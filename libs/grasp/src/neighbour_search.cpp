#include "neighbour_search.h"

#include <Eigen/SVD>
#include <tbb/parallel_for.h>
#include <algorithm>
#include <cmath>

#include "fvg/core/error.h"

namespace fvg::internal {
namespace {

// Link clearances beyond this are reported as this (the search around a capsule stops there).
// The criterion itself needs only the sign: candidates are tested with a horizon of 0 (points
// within a link's radius only, a sixth of the cells), and the value is measured up to this
// horizon for the contacts of a grasp (MakeGrasp).
constexpr double kLinkHorizon = 0.02;

double ExcessOverJointLimits(const FingerModel& finger, const Eigen::VectorXd& q) {
  double excess = 0.0;
  for (int i = 0; i < finger.dof() && i < q.size(); ++i)
    excess = std::max({excess, finger.joints[i].lower - q[i], q[i] - finger.joints[i].upper});
  return excess;
}

bool IsViolation(DiscardReason reason) { return reason == DiscardReason::kCei || reason == DiscardReason::kEegi; }

// A candidate's point as a contact (no joints or recorded criteria).
GraspContact ContactOf(const CandidateEval& c) {
  GraspContact contact;
  contact.grid_index = c.grid_index;
  contact.position = c.position;
  contact.normal = c.normal;
  contact.lost = c.lost;
  return contact;
}

}  // namespace

bool Ranking::Better(double score_a, double score_b) const { return score_a > score_b; }

bool Ranking::Beats(double candidate, double target) const {
  return candidate > target + std::abs(target) * min_relative_gain;
}

NeighbourSearch::NeighbourSearch(const HandModel& hand, const LocalPlannerOptions& options)
    : hand_(hand), options_(options), estimator_(options.normals) {
  links_checked_ = false;
  if (options_.check_link_collisions)
    for (const auto& f : hand_.fingers) links_checked_ = links_checked_ || f.link_radius > 0.0;
  for (const GraspCriterion& criterion : GraspCriteria()) {
    enabled_[static_cast<int>(criterion.reason)] = criterion.enabled(options_, hand_);
    thresholds_[static_cast<int>(criterion.reason)] = criterion.threshold(options_);
  }
  slot_.resize(hand_.finger_count());
  stamp_.resize(hand_.finger_count());
}

void NeighbourSearch::SetSurface(const SurfaceSnapshot& s, const std::vector<Eigen::Vector3d>* normals) {
  const std::size_t n = s.positions.size();
  Require(n >= 3, "planner: a snapshot needs at least 3 points");
  Require(s.states.empty() || s.states.size() == n, "planner: snapshot states do not match its positions");
  Require(s.topology && s.topology->size() == n, "planner: snapshot topology does not match its positions");
  surface_ = &s;
  ++epoch_;
  palm_inside_known_ = false;
  force_closure_.clear();
  scale_ = ObjectTorqueScale(s);
  pool_used_ = 0;
  for (int f = 0; f < hand_.finger_count(); ++f) {
    if (stamp_[f].size() != n) {
      slot_[f].assign(n, nullptr);
      stamp_[f].assign(n, 0u);  // epoch_ >= 1 from here on: no point is cached
    }
  }
  if (links_checked_) {
    // Links are tested against the surface found so far: fixed points (and those that entered
    // the hull once); a point still moving is only known to lie outside the object.
    std::vector<char> found(n, 1);
    for (std::size_t i = 0; i < n; ++i)
      found[i] = s.states.empty() || s.states[i] == PointState::kFixed || s.states[i] == PointState::kEntered;
    double radius = 0.0;
    for (const auto& f : hand_.fingers) radius = std::max(radius, f.link_radius);
    points_.Build(s.positions, found, 2.0 * radius);
  }
  estimator_ready_ = false;
  if (normals) {
    Require(normals->size() == n, "planner: one normal per surface point expected");
    normal_cache_ = *normals;
    normal_known_.assign(n, 1);
    normals_persist_ = false;
    return;
  }
  if (options_.use_snapshot_normals && s.normals.size() == n) {
    normal_cache_.resize(n);
    for (std::size_t i = 0; i < n; ++i) normal_cache_[i] = s.normals[i].normalized();
    normal_known_.assign(n, 1);
    normals_persist_ = false;
    return;
  }
  if (normals_persist_ && normals_topology_ == s.topology.get() && previous_positions_.size() == n) {
    InvalidateMovedNormals(s);
  } else {
    normal_cache_.assign(n, Eigen::Vector3d::Zero());
    normal_known_.assign(n, 0);
    normal_neighbourhood_.assign(n, {});
    normal_bound2_.assign(n, 0.0);
  }
  normals_persist_ = true;
  normals_topology_ = s.topology.get();
  previous_positions_ = s.positions;
  previous_lost_.resize(n);
  for (std::size_t i = 0; i < n; ++i) previous_lost_[i] = Lost(static_cast<int>(i));
}

void NeighbourSearch::InvalidateMovedNormals(const SurfaceSnapshot& s) {
  const std::size_t n = s.positions.size();
  std::vector<char> moved(n, 0);
  bool any = false;
  for (std::size_t i = 0; i < n; ++i) {
    moved[i] = previous_lost_[i] != static_cast<char>(Lost(static_cast<int>(i))) || s.positions[i] != previous_positions_[i];
    any = any || moved[i];
  }
  if (!any) return;
  double largest2 = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    if (normal_known_[i]) largest2 = std::max(largest2, normal_bound2_[i]);
  std::vector<char> index_moved(n, 0);
  for (std::size_t i = 0; i < n; ++i) index_moved[i] = moved[i] && !Lost(static_cast<int>(i));
  moved_.Build(s.positions, index_moved, std::max(1e-4, std::sqrt(largest2)));
  for (std::size_t i = 0; i < n; ++i) {
    if (!normal_known_[i]) continue;
    bool stale = moved[i];
    for (int j : normal_neighbourhood_[i]) stale = stale || moved[j];
    if (!stale && !moved_.empty()) {
      // A moved point inside the bound (slightly inflated against rounding: float distances).
      const double bound = std::sqrt(normal_bound2_[i]) * (1.0 + 1e-4) + 1e-9;
      stale = moved_.SegmentClearance(s.positions[i], s.positions[i], 0.0, bound, 0.0) < bound;
    }
    if (stale) normal_known_[i] = 0;
  }
}

void NeighbourSearch::EnsureEstimator() {
  if (estimator_ready_) return;
  const SurfaceSnapshot& s = *surface_;
  const std::size_t n = s.positions.size();
  std::vector<Eigen::Vector3d>& points = estimator_points_;
  std::vector<Eigen::Vector3d>& outward = estimator_outward_;
  points.clear();
  outward.clear();
  estimator_index_.assign(n, -1);
  estimator_grid_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    if (Lost(static_cast<int>(i))) continue;
    estimator_index_[i] = static_cast<int>(points.size());
    estimator_grid_.push_back(static_cast<int>(i));
    points.push_back(s.positions[i]);
    outward.push_back(Outward(static_cast<int>(i)));
  }
  estimator_.SetInput(points, outward);
  estimator_ready_ = true;
}

bool NeighbourSearch::PalmInsideSurface() {
  if (palm_inside_known_) return palm_inside_;
  palm_inside_known_ = true;
  palm_inside_ = false;
  palm_depth_ = 0.0;
  const SurfaceSnapshot& s = *surface_;
  const Eigen::Vector3d offset = world_from_palm_.translation - s.center;
  const double distance = offset.norm();
  if (!(distance > 0.0)) return palm_inside_;
  const Eigen::Vector3d direction = offset / distance;
  int nearest = -1;
  double best = -2.0;
  for (std::size_t i = 0; i < s.positions.size(); ++i) {
    const double d = s.topology->directions[i].dot(direction);
    if (d > best) best = d, nearest = static_cast<int>(i);
  }
  // Only a point the compression has found counts (a moving one is known only to lie outside).
  const bool found = nearest >= 0 && (s.states.empty() || s.states[nearest] == PointState::kFixed ||
                                      s.states[nearest] == PointState::kEntered);
  if (!found) return palm_inside_;
  const double surface_distance = (s.positions[nearest] - s.center).norm();
  if (surface_distance > distance) {
    palm_inside_ = true;
    palm_depth_ = surface_distance - distance;
  }
  return palm_inside_;
}

Eigen::Vector3d NeighbourSearch::Outward(int gi) const {
  const auto& topo = surface_->topology;
  if (topo && topo->size() == surface_->positions.size()) return topo->directions[gi];
  const Eigen::Vector3d d = surface_->positions[gi] - surface_->center;
  return d.norm() > 0 ? Eigen::Vector3d(d.normalized()) : Eigen::Vector3d::UnitZ();
}

Eigen::Vector3d NeighbourSearch::Normal(int gi) {
  if (!normal_known_[gi]) {
    if (Lost(gi)) return Outward(gi);
    EnsureEstimator();
    std::vector<int> neighbourhood;
    double bound2 = 0.0;
    normal_cache_[gi] = estimator_.Normal(estimator_index_[gi], &neighbourhood, &bound2);
    for (int& j : neighbourhood) j = estimator_grid_[j];
    normal_neighbourhood_[gi] = std::move(neighbourhood);
    normal_bound2_[gi] = bound2;
    normal_known_[gi] = 1;
  }
  return normal_cache_[gi];
}

bool CriterionContext::links_checked() const { return search_.links_checked_; }

void CriterionContext::SolveIk() {
  CandidateEval& c = *contact_;
  const IkResult ik = SolveFingerIk(search_.hand_.fingers[finger_], search_.world_from_palm_, c.position, *seed_,
                                    search_.options_.ik);
  c.joints = ik.joints;
  c.condition = ik.condition;
  c.ik_error = ik.error;
}

double CriterionContext::JointLimitExcess() {
  return ExcessOverJointLimits(search_.hand_.fingers[finger_], contact_->joints);
}

void CriterionContext::FingerJacobian() {
  CandidateEval& c = *contact_;
  const Eigen::MatrixXd jacobian = FingertipJacobian(search_.hand_.fingers[finger_], search_.world_from_palm_, c.joints);
  const Eigen::VectorXd s = SingularValues(jacobian);
  c.sigma_max = s[0];
  c.sigma_min = s[std::min<int>(2, static_cast<int>(s.size()) - 1)];
}

double CriterionContext::ApproachClearance() {
  CandidateEval& c = *contact_;
  c.links = MakeFingerCapsules(search_.hand_.fingers[finger_], search_.world_from_palm_, c.joints);
  const Eigen::Vector3d& last_joint = c.links.points[c.links.points.size() - 2];
  return (last_joint - c.position).dot(c.normal);
}

double CriterionContext::LinkSurfaceClearance() {
  // Every link chain starts at the palm: inside the surface, no link clears it.
  if (search_.PalmInsideSurface()) return -search_.palm_depth_;
  // >= 0 (passes) exactly when the full measurement would be: 0 then stands for "clear".
  return fvg::LinkSurfaceClearance(contact_->links, search_.points_, 0.0, 0.0);
}

double CriterionContext::MinFingertipDistance() {
  const int n = search_.hand_.finger_count();
  double closest2 = std::numeric_limits<double>::infinity();
  bool same_point = false;
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b) {
      closest2 = std::min(closest2, (contacts_[a]->position - contacts_[b]->position).squaredNorm());
      same_point = same_point || contacts_[a]->grid_index == contacts_[b]->grid_index;
    }
  return same_point ? 0.0 : std::sqrt(closest2);
}

double CriterionContext::LinkClearance() {
  const int n = search_.hand_.finger_count();
  double clearance = std::numeric_limits<double>::infinity();
  for (int a = 0; a < n && clearance >= 0.0; ++a)
    for (int b = a + 1; b < n && clearance >= 0.0; ++b)
      clearance = std::min(clearance, CapsulesClearance(contacts_[a]->links, contacts_[b]->links, 0.0));
  return clearance;
}

double CriterionContext::HandCondition() {
  const int n = search_.hand_.finger_count();
  double largest = 0.0, smallest = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    largest = std::max(largest, contacts_[i]->sigma_max);
    smallest = std::min(smallest, contacts_[i]->sigma_min);
  }
  return smallest > 1e-12 ? largest / smallest : std::numeric_limits<double>::infinity();
}

const GraspGeometry& CriterionContext::GripPlane() {
  const int n = search_.hand_.finger_count();
  std::vector<Eigen::Vector3d>& positions = search_.scratch_positions_;
  std::vector<Eigen::Vector3d>& normals = search_.scratch_normals_;
  positions.resize(n);
  normals.resize(n);
  for (int i = 0; i < n; ++i) {
    positions[i] = contacts_[i]->position;
    normals[i] = contacts_[i]->normal;
  }
  search_.geometry_.Indices(positions.data(), normals.data(), n, &combination_->geometry);
  return combination_->geometry;
}

const GraspGeometry& CriterionContext::OuterPolygon() {
  search_.geometry_.Prism(&combination_->geometry, false);
  return combination_->geometry;
}

bool NeighbourSearch::PassesCriteria(CriterionScope scope, CriterionContext& context, DiscardReason* failed) const {
  for (const GraspCriterion& criterion : GraspCriteria()) {
    if (criterion.scope != scope) continue;
    const double value = criterion.measure(context);
    const int index = static_cast<int>(criterion.reason);
    if (enabled_[index] && !criterion.Passes(value, thresholds_[index])) {
      *failed = criterion.reason;
      return false;
    }
  }
  return true;
}

CandidateEval NeighbourSearch::EvaluateContact(int finger_index, int grid_index, const Eigen::Vector3d& position,
                                               const Eigen::Vector3d& normal, const Eigen::VectorXd& seed) {
  CandidateEval c;
  c.grid_index = grid_index;
  c.position = position;
  c.normal = normal;
  c.joints = seed;  // until the IK has run
  CriterionContext context(*this, finger_index, seed, &c);
  c.ok = PassesCriteria(CriterionScope::kContact, context, &c.reason);
  return c;
}

const CandidateEval& NeighbourSearch::Candidate(int finger, int gi, const Eigen::VectorXd& seed) {
  if (stamp_[finger][gi] == epoch_) return *slot_[finger][gi];
  stamp_[finger][gi] = epoch_;
  if (pool_used_ == pool_.size()) pool_.emplace_back();
  CandidateEval& slot = pool_[pool_used_++];
  slot_[finger][gi] = &slot;
  if (Lost(gi)) {  // fails the first criterion (kLostPoint) without any IK
    slot = CandidateEval{};
    slot.grid_index = gi;
    slot.lost = true;
    slot.position = surface_->positions[gi];
    slot.normal = Outward(gi);
    slot.joints = seed;
    CriterionContext context(*this, finger, seed, &slot);
    slot.ok = PassesCriteria(CriterionScope::kContact, context, &slot.reason);
  } else {
    slot = EvaluateContact(finger, gi, surface_->positions[gi], Normal(gi), seed);
    ++ik_solves_;
  }
  return slot;
}

void NeighbourSearch::PrefetchCandidates(const std::vector<CandidateRequest>& requests) {
  // Fewer than this are left to Candidate(): a parallel loop costs more than it saves there.
  constexpr std::size_t kMinParallel = 8;
  std::vector<CandidateRequest> todo;
  todo.reserve(requests.size());
  for (const CandidateRequest& r : requests) {
    if (stamp_[r.finger][r.grid_index] == epoch_ || Lost(r.grid_index)) continue;  // lost: no IK, Candidate's own path
    bool again = false;
    for (const CandidateRequest& t : todo) again = again || (t.finger == r.finger && t.grid_index == r.grid_index);
    if (!again) todo.push_back(r);
  }
  if (todo.size() < kMinParallel) return;
  // What the contact criteria read lazily, ready before the threads read it: each point's normal
  // (distinct points write distinct cache entries; the estimator built first, only when a normal
  // is missing, as Normal() would) and the palm's inside test.
  std::vector<int> points;
  for (const CandidateRequest& r : todo)
    if (!normal_known_[r.grid_index] && std::find(points.begin(), points.end(), r.grid_index) == points.end())
      points.push_back(r.grid_index);
  if (!points.empty()) {
    EnsureEstimator();
    tbb::parallel_for(std::size_t{0}, points.size(), [&](std::size_t k) { Normal(points[k]); });
  }
  if (links_checked_) PalmInsideSurface();
  std::vector<CandidateEval> evaluated(todo.size());
  tbb::parallel_for(std::size_t{0}, todo.size(), [&](std::size_t k) {
    const CandidateRequest& r = todo[k];
    evaluated[k] = EvaluateContact(r.finger, r.grid_index, surface_->positions[r.grid_index],
                                   normal_cache_[r.grid_index], *r.seed);
  });
  // Cached as Candidate() caches them.
  for (std::size_t k = 0; k < todo.size(); ++k) {
    const CandidateRequest& r = todo[k];
    stamp_[r.finger][r.grid_index] = epoch_;
    if (pool_used_ == pool_.size()) pool_.emplace_back();
    CandidateEval& slot = pool_[pool_used_++];
    slot_[r.finger][r.grid_index] = &slot;
    slot = std::move(evaluated[k]);
    ++ik_solves_;
  }
}

double NeighbourSearch::Deviation(const GraspGeometry& g) const { return ForceDeviation(g, options_); }

double NeighbourSearch::Score(const GraspGeometry& g, double deviation) const {
  (void)deviation;
  return ObjectiveScore(g, options_, scale_);
}

double NeighbourSearch::Violation(const GraspGeometry& g) const {
  return std::max(0.0, g.cei_deg - options_.max_cei_deg) / std::max(1e-9, options_.max_cei_deg) +
         std::max(0.0, g.eegi_deg - options_.max_eegi_deg) / std::max(1e-9, options_.max_eegi_deg);
}

Ranking NeighbourSearch::ObjectiveRanking() const {
  Ranking r;
  r.min_relative_gain = options_.min_relative_gain;
  return r;
}

bool NeighbourSearch::EvaluateCombination(const CandidateEval* const* contacts, ComboEval* out) {
  ComboEval& e = *out;
  e.passed = false;
  e.min_fingertip_distance = kNaN;
  e.link_clearance = kNaN;
  e.hand_condition = kNaN;
  e.deviation = kNaN;
  CriterionContext context(*this, contacts, out);
  if (!PassesCriteria(CriterionScope::kCombination, context, &e.reason)) return false;
  e.deviation = Deviation(e.geometry);
  e.passed = true;
  return true;
}

Grasp NeighbourSearch::MakeGrasp(const std::vector<const CandidateEval*>& contacts) {
  Grasp grasp;
  grasp.snapshot_iteration = surface_ ? surface_->iteration : -1;
  std::vector<Eigen::Vector3d> positions, normals;
  std::optional<DiscardReason> local_reason;
  for (const auto* c : contacts) {
    GraspContact gc = ContactOf(*c);
    gc.joints = c->joints;
    gc.ik_error = c->ik_error;
    gc.joint_limit_excess = c->joint_limit_excess;
    gc.finger_condition = c->condition;
    gc.approach_clearance = c->approach_clearance;
    gc.link_surface_clearance = c->link_surface_clearance;
    if (links_checked_ && c->link_surface_clearance == 0.0)  // clear: how far, up to the horizon
      gc.link_surface_clearance = fvg::LinkSurfaceClearance(c->links, points_, kLinkHorizon, 0.0);
    grasp.contacts.push_back(gc);
    positions.push_back(c->position);
    normals.push_back(c->normal);
    if (!c->ok && (!local_reason || c->reason < *local_reason)) local_reason = c->reason;
  }
  grasp.geometry = EvaluateGraspGeometry(positions, normals);
  if (!local_reason) {
    ComboEval e;
    grasp.acceptable = EvaluateCombination(contacts.data(), &e);
    grasp.min_fingertip_distance = e.min_fingertip_distance;
    grasp.hand_condition = e.hand_condition;
    if (!grasp.acceptable) grasp.rejection = e.reason;
    if (links_checked_ && (e.passed || e.reason != DiscardReason::kSafetyDistance)) {
      double clearance = std::numeric_limits<double>::infinity();  // exact, for the record
      for (std::size_t a = 0; a < contacts.size(); ++a)
        for (std::size_t b = a + 1; b < contacts.size(); ++b)
          clearance = std::min(clearance, CapsulesClearance(contacts[a]->links, contacts[b]->links));
      grasp.link_clearance = clearance;
    }
  } else {
    grasp.rejection = local_reason;
  }
  grasp.deviation = Deviation(grasp.geometry);
  grasp.score = Score(grasp.geometry, grasp.deviation);
  return grasp;
}

Grasp NeighbourSearch::EvaluateIndices(const std::vector<int>& indices, const std::vector<Eigen::VectorXd>& seeds) {
  std::vector<const CandidateEval*> contacts;
  for (int f = 0; f < hand_.finger_count(); ++f) contacts.push_back(&Candidate(f, indices[f], seeds[f]));
  return MakeGrasp(contacts);
}

std::vector<std::vector<int>> NeighbourSearch::NeighbourhoodOf(const Grasp& centre) const {
  const auto& neighbors = surface_->topology->neighbors;
  std::vector<std::vector<int>> out(centre.contacts.size());
  for (std::size_t f = 0; f < centre.contacts.size(); ++f) {
    const int gi = centre.contacts[f].grid_index;
    out[f].push_back(gi);
    for (int nb : neighbors[gi])
      if (nb >= 0) out[f].push_back(nb);
  }
  return out;
}

NeighbourSearch::ScanResult NeighbourSearch::Scan(const Grasp& centre, const Ranking& ranking,
                                                  const std::vector<std::vector<int>>* previous, bool track_violation,
                                                  DiscardCounts* counts) {
  const int n = hand_.finger_count();
  const std::vector<std::vector<int>> indices = NeighbourhoodOf(centre);
  std::vector<std::vector<const CandidateEval*>> lists(n);
  std::vector<std::vector<char>> seen(n);
  {
    std::vector<CandidateRequest> requests;
    for (int f = 0; f < n; ++f)
      for (int gi : indices[f]) requests.push_back({f, gi, &centre.contacts[f].joints});
    PrefetchCandidates(requests);
  }
  for (int f = 0; f < n; ++f) {
    const Eigen::VectorXd& seed = centre.contacts[f].joints;
    for (int gi : indices[f]) {
      lists[f].push_back(&Candidate(f, gi, seed));
      seen[f].push_back(previous && std::find((*previous)[f].begin(), (*previous)[f].end(), gi) != (*previous)[f].end());
    }
  }
  ScanResult result;
  std::vector<int> digit(n, 0);
  std::vector<const CandidateEval*> combo(n);
  ComboEval e;
  for (;;) {
    bool all_seen = previous != nullptr;
    std::optional<DiscardReason> local;
    for (int f = 0; f < n; ++f) {
      combo[f] = lists[f][digit[f]];
      all_seen = all_seen && seen[f][digit[f]];
      if (!combo[f]->ok && (!local || combo[f]->reason < *local)) local = combo[f]->reason;
    }
    if (all_seen) {
      // Ranked in the previous scan, whose best is the centre: it cannot beat the centre.
    } else if (local) {
      counts->Add(*local);
    } else if (!EvaluateCombination(combo.data(), &e)) {
      counts->Add(e.reason);
      if (track_violation && IsViolation(e.reason)) result.OfferViolating(combo, Violation(e.geometry));
    } else {
      counts->AddPassed();
      result.OfferPassed(combo, e, Score(e.geometry, e.deviation), ranking);
    }
    int f = 0;
    while (f < n && ++digit[f] == static_cast<int>(lists[f].size())) digit[f++] = 0;
    if (f == n) break;
  }
  return result;
}

void NeighbourSearch::ScanResult::OfferPassed(const std::vector<const CandidateEval*>& combo, const ComboEval& e,
                                              double score, const Ranking& ranking) {
  if (!best.empty() && !ranking.Better(score, best_score)) return;
  best = combo;
  best_deviation = e.deviation;
  best_area = e.geometry.prism_area;
  best_score = score;
}

void NeighbourSearch::ScanResult::OfferViolating(const std::vector<const CandidateEval*>& combo, double violation) {
  if (!(violation < least_violation)) return;
  least_violation = violation;
  least_violating = combo;
}

NeighbourSearch::ScanResult NeighbourSearch::WideScan(const Grasp& centre, const Ranking& ranking,
                                                      DiscardCounts* counts) {
  const auto& neighbors = surface_->topology->neighbors;
  const std::vector<int> current = centre.indices();
  const int n = hand_.finger_count();
  std::vector<Eigen::VectorXd> seeds;
  for (const auto& c : centre.contacts) seeds.push_back(c.joints);
  // Per finger, the points within restore_rings rings of its contact (breadth first).
  std::vector<std::vector<int>> regions(n);
  for (int f = 0; f < n; ++f) {
    std::vector<int>& region = regions[f];
    region = {current[f]};
    std::size_t begin = 0;
    for (int r = 0; r < options_.restore_rings; ++r) {
      const std::size_t end = region.size();
      for (std::size_t k = begin; k < end; ++k)
        for (int nb : neighbors[region[k]])
          if (nb >= 0 && std::find(region.begin(), region.end(), nb) == region.end()) region.push_back(nb);
      begin = end;
    }
  }
  {
    std::vector<CandidateRequest> requests;
    for (int f = 0; f < n; ++f) requests.push_back({f, current[f], &seeds[f]});
    for (int f = 0; f < n; ++f)
      for (int gi : regions[f]) requests.push_back({f, gi, &seeds[f]});
    PrefetchCandidates(requests);
  }
  std::vector<const CandidateEval*> base(n);
  for (int f = 0; f < n; ++f) base[f] = &Candidate(f, current[f], seeds[f]);
  ScanResult result;
  ComboEval e;
  for (int f = 0; f < n; ++f) {
    for (int gi : regions[f]) {
      std::vector<const CandidateEval*> trial = base;
      trial[f] = &Candidate(f, gi, seeds[f]);
      std::optional<DiscardReason> local;
      for (const auto* c : trial)
        if (!c->ok && (!local || c->reason < *local)) local = c->reason;
      if (local) {
        counts->Add(*local);  // these trials are counted too
        continue;
      }
      if (EvaluateCombination(trial.data(), &e)) {
        counts->AddPassed();
        result.OfferPassed(trial, e, Score(e.geometry, e.deviation), ranking);
      } else {
        counts->Add(e.reason);
        if (IsViolation(e.reason)) result.OfferViolating(trial, Violation(e.geometry));
      }
    }
  }
  return result;
}

bool NeighbourSearch::RepairContacts(const Grasp& centre, std::vector<const CandidateEval*>* repaired) {
  const auto& neighbors = surface_->topology->neighbors;
  const int n = hand_.finger_count();
  repaired->assign(n, nullptr);
  bool changed = false;
  for (int f = 0; f < n; ++f) {
    const int start = centre.contacts[f].grid_index;
    const Eigen::VectorXd& seed = centre.contacts[f].joints;
    const CandidateEval& own = Candidate(f, start, seed);
    if (own.ok) {
      (*repaired)[f] = &own;
      continue;
    }
    // Breadth first over the rings: the nearest passing point (ties: the first in ring order).
    std::vector<int> region = {start};
    std::size_t begin = 0;
    for (int r = 0; r < options_.restore_rings && !(*repaired)[f]; ++r) {
      const std::size_t end = region.size();
      for (std::size_t k = begin; k < end; ++k)
        for (int nb : neighbors[region[k]])
          if (nb >= 0 && std::find(region.begin(), region.end(), nb) == region.end()) region.push_back(nb);
      for (std::size_t k = end; k < region.size() && !(*repaired)[f]; ++k) {
        const CandidateEval& c = Candidate(f, region[k], seed);
        if (c.ok) (*repaired)[f] = &c;
      }
      begin = end;
    }
    if (!(*repaired)[f]) return false;
    changed = true;
  }
  return changed;
}

int NeighbourSearch::ClimbRanking(Grasp* target, const Ranking& ranking, int moves_left, DiscardCounts* counts,
                                  const std::function<void(const Grasp&)>& on_move) {
  int moves = 0;
  std::vector<std::vector<int>> previous;
  bool have_previous = false;
  while (moves < moves_left) {
    const ScanResult scan = Scan(*target, ranking, have_previous ? &previous : nullptr, false, counts);
    if (scan.best.empty() || !ranking.Beats(scan.best_score, target->score))
      break;
    previous = NeighbourhoodOf(*target);
    have_previous = true;
    *target = MakeGrasp(scan.best);
    ++moves;
    if (on_move) on_move(*target);
  }
  return moves;
}

NeighbourSearch::ClimbResult NeighbourSearch::Climb(Grasp start, bool allow_restoration, bool final_surface,
                                                    DiscardCounts* counts,
                                                    const std::function<void(const Grasp&)>& on_move) {
  ClimbResult out;
  Grasp& target = out.grasp;
  target = std::move(start);
  const int max_moves = options_.max_moves_per_snapshot;
  const Ranking ranking = ObjectiveRanking();
  const bool restore = allow_restoration && options_.restore_feasibility;
  auto move_to = [&](const std::vector<const CandidateEval*>& contacts) {
    target = MakeGrasp(contacts);
    ++out.moves;
    if (on_move) on_move(target);
  };

  // Reach the feasible set: from an unacceptable target the best passing neighbour (any beats
  // it), else feasibility restoration, else every candidate is dropped.
  while (!target.acceptable) {
    ScanResult scan = Scan(target, ranking, nullptr, restore, counts);
    if (!scan.best.empty()) {
      move_to(scan.best);
      if (out.moves >= max_moves) return out;
      break;
    }
    const bool restorable = target.rejection && IsViolation(*target.rejection);
    const double target_violation = Violation(target.geometry);
    if (restore && !restorable && out.moves < max_moves) {
      // A kinematic or link failure (new surface points under a link, say) has no violation to
      // descend: the fingers slide one at a time within restore_rings rings to a passing grasp.
      const ScanResult wide = WideScan(target, ranking, counts);
      if (!wide.best.empty()) {
        move_to(wide.best);
        ++out.restorations;
        continue;
      }
      // Several fingers fail their contact criteria: each moves to its nearest passing point
      // (ring by ring), and the grasp goes on from there when only CEI/EEGI are left to restore.
      std::vector<const CandidateEval*> repaired;
      if (RepairContacts(target, &repaired)) {
        ComboEval e;
        const bool passes = EvaluateCombination(repaired.data(), &e);
        if (passes) counts->AddPassed(); else counts->Add(e.reason);
        if (passes || IsViolation(e.reason)) {
          move_to(repaired);
          ++out.restorations;
          continue;
        }
      }
    }
    if (restore && restorable && out.moves < max_moves && !(scan.least_violation < target_violation - 1e-12)) {
      // Plateau of V (a flat face): move one finger at a time within restore_rings rings.
      ScanResult wide = WideScan(target, ranking, counts);
      if (wide.least_violation < scan.least_violation) {
        scan.least_violation = wide.least_violation;
        scan.least_violating = wide.least_violating;
      }
      if (!wide.best.empty()) scan.least_violating = wide.best, scan.least_violation = 0.0;
    }
    if (restore && restorable && !scan.least_violating.empty() && scan.least_violation < target_violation - 1e-12 &&
        out.moves < max_moves) {
      move_to(scan.least_violating);  // one step toward the feasible set
      ++out.restorations;
      continue;
    }
    out.all_dropped = true;
    return out;
  }

  out.moves += ClimbRanking(&target, ranking, max_moves - out.moves, counts, on_move);
  // Forces first: a local optimum whose D is still above the margin sits, as a rule, on a plateau
  // of the visual hull's piecewise constant normals (its faces lie between the views), where no
  // neighbour changes D. On the final surface single-finger moves within restore_rings rings look
  // past it (only there: earlier surfaces still change under the fingers).
  while (final_surface && options_.objective == PlannerObjective::kLexicographic && restore &&
         target.deviation > options_.lexicographic_margin && out.moves < max_moves) {
    const ScanResult wide = WideScan(target, ranking, counts);
    if (wide.best.empty() || !ranking.Beats(wide.best_score, target.score)) break;
    // D is a proxy: a step that loses force closure is no better grasp.
    // (the step's closure first: when it holds, the target's needs no hull)
    if (!ForceClosure(wide.best) && ForceClosure(target.contacts)) break;
    move_to(wide.best);
    out.moves += ClimbRanking(&target, ranking, max_moves - out.moves, counts, on_move);
  }
  return out;
}

bool NeighbourSearch::ForceClosure(const std::vector<GraspContact>& contacts) const {
  std::vector<Eigen::Vector3d> p, n;
  std::vector<int> key;
  for (const auto& c : contacts) {
    if (c.lost) return false;
    p.push_back(c.position);
    n.push_back(c.normal);
    key.push_back(c.grid_index);
  }
  // A grid point's position and normal are fixed for the surface: the same contacts, the same answer.
  const bool on_grid = std::all_of(key.begin(), key.end(), [](int gi) { return gi >= 0; });
  if (on_grid) {
    const auto known = force_closure_.find(key);
    if (known != force_closure_.end()) return known->second;
  }
  WrenchQualityOptions wrench = options_.wrench;
  if (!(wrench.torque_scale > 0.0)) wrench.torque_scale = scale_;
  const bool closure = RobustForceClosure(p, n, surface_->center, wrench);
  if (on_grid) force_closure_.emplace(std::move(key), closure);
  return closure;
}

bool NeighbourSearch::ForceClosure(const std::vector<const CandidateEval*>& contacts) const {
  std::vector<GraspContact> copy;
  for (const auto* c : contacts) copy.push_back(ContactOf(*c));
  return ForceClosure(copy);
}

}  // namespace fvg::internal
