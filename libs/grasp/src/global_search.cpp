#include "fvg/grasp/global_search.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "fvg/core/error.h"
#include "fvg/core/progress.h"
#include "fvg/grasp/normals.h"
#include "planner_internal.h"

namespace fvg {

using namespace internal;

bool GlobalSearchOptions::Check(std::string* why) const {
  if (!(normal_tolerance_deg > 0 && normal_tolerance_deg <= 180)) {
    if (why) *why = "global search normal tolerance must be in (0, 180] degrees";
    return false;
  }
  if (max_points < 0 || refine_top < 0) {
    if (why) *why = "global search max_points and refine_top must be >= 0";
    return false;
  }
  if (max_triples < 1) {
    if (why) *why = "global search max_triples must be >= 1";
    return false;
  }
  return true;
}

namespace {

// Hash grid over unit normals (cells of size `cell` in R^3).
struct NormalGrid {
  double cell;
  std::unordered_map<long long, std::vector<int>> cells;
  static long long Key(int x, int y, int z) { return (long long)(x + 1024) << 22 | (long long)(y + 1024) << 11 | (z + 1024); }
  void Insert(const Eigen::Vector3d& n, int id) {
    cells[Key(int(std::floor(n.x() / cell)), int(std::floor(n.y() / cell)), int(std::floor(n.z() / cell)))].push_back(id);
  }
  template <class F>
  void Query(const Eigen::Vector3d& n, double radius, F&& visit) const {
    const int r = int(std::ceil(radius / cell));
    const int cx = int(std::floor(n.x() / cell)), cy = int(std::floor(n.y() / cell)), cz = int(std::floor(n.z() / cell));
    for (int x = cx - r; x <= cx + r; ++x)
      for (int y = cy - r; y <= cy + r; ++y)
        for (int z = cz - r; z <= cz + r; ++z) {
          auto it = cells.find(Key(x, y, z));
          if (it == cells.end()) continue;
          for (int id : it->second) visit(id);
        }
  }
};

}  // namespace

GlobalSearchResult GlobalGraspSearch(const HandModel& hand, const Rigid3d& world_from_palm,
                                     const SurfaceSnapshot& surface, const LocalPlannerOptions& planner_options,
                                     const GlobalSearchOptions& options) {
  std::string why;
  Require(options.Check(&why), why);
  Stopwatch watch;
  GlobalSearchResult result;
  if (hand.finger_count() != 3) {
    result.message = "the global search handles three-finger hands only";
    return result;
  }
  const std::size_t n = surface.positions.size();
  Require(surface.topology && surface.topology->size() == n, "global search: snapshot without topology");
  auto lost = [&](std::size_t i) { return !surface.states.empty() && surface.states[i] == PointState::kLost; };

  // Normals as the planner sees them.
  std::vector<Eigen::Vector3d> normals(n, Eigen::Vector3d::Zero());
  if (planner_options.use_snapshot_normals && surface.normals.size() == n) {
    for (std::size_t i = 0; i < n; ++i) normals[i] = surface.normals[i].normalized();
  } else {
    std::vector<Eigen::Vector3d> points, outward;
    std::vector<std::size_t> ids;
    for (std::size_t i = 0; i < n; ++i) {
      if (lost(i)) continue;
      ids.push_back(i);
      points.push_back(surface.positions[i]);
      outward.push_back(surface.topology->directions[i]);
    }
    const auto estimated = EstimateOutwardNormals(points, outward, planner_options.normals);
    for (std::size_t k = 0; k < ids.size(); ++k) normals[ids[k]] = estimated[k];
  }

  // Points of the exhaustive stage: all, or one per voxel.
  std::vector<std::size_t> usable;
  for (std::size_t i = 0; i < n; ++i)
    if (!lost(i)) usable.push_back(i);
  std::vector<std::size_t> searched = usable;
  if (options.max_points > 0 && static_cast<int>(usable.size()) > options.max_points) {
    double spacing = 0.0;
    int count = 0;
    for (std::size_t i : usable)
      for (int nb : surface.topology->neighbors[i])
        if (nb >= 0 && !lost(nb)) { spacing += (surface.positions[nb] - surface.positions[i]).norm(); ++count; }
    spacing = count > 0 ? spacing / count : 1e-3;
    for (double voxel = spacing;; voxel *= 1.25) {
      std::unordered_map<long long, std::size_t> kept;
      for (std::size_t i : usable) {
        const Eigen::Vector3d v = surface.positions[i] / voxel;
        const long long key = ((long long)std::floor(v.x()) + 100000) * 200003LL * 200003LL +
                              ((long long)std::floor(v.y()) + 100000) * 200003LL + ((long long)std::floor(v.z()) + 100000);
        kept.emplace(key, i);
      }
      if (static_cast<int>(kept.size()) <= options.max_points) {
        searched.clear();
        for (const auto& kv : kept) searched.push_back(kv.second);
        std::sort(searched.begin(), searched.end());
        result.voxel_size = voxel;
        break;
      }
    }
  }
  result.searched_points = static_cast<long long>(searched.size());

  // Local kinematic index of every searched point for every finger (seeded at rest).
  std::vector<std::vector<CandidateEval>> reachable(3);
  for (int f = 0; f < 3; ++f) {
    const FingerModel& finger = hand.fingers[f];
    const Eigen::Vector3d first_joint = world_from_palm * (finger.palm_from_base * finger.joints[0].origin);
    for (std::size_t i : searched) {
      if ((surface.positions[i] - first_joint).norm() > finger.Reach()) continue;
      CandidateEval c = EvaluateLocal(finger, world_from_palm, static_cast<int>(i), surface.positions[i], normals[i],
                                      finger.rest, planner_options);
      if (c.ok) reachable[f].push_back(std::move(c));
    }
    result.reachable.push_back(static_cast<long long>(reachable[f].size()));
  }

  const double tol = options.normal_tolerance_deg * M_PI / 180.0;
  const double chord = 2.0 * std::sin(0.5 * tol);
  NormalGrid grid{std::max(chord, 0.02), {}};
  for (std::size_t k = 0; k < reachable[2].size(); ++k) grid.Insert(reachable[2][k].normal, static_cast<int>(k));
  const double cos_lo = std::cos(std::min(M_PI, (120.0 * M_PI / 180.0) + tol));
  const double cos_hi = std::cos(std::max(0.0, (120.0 * M_PI / 180.0) - tol));
  const double chord2 = chord * chord;
  const double sin_tol = std::sin(tol);

  // The best `keep` triples (score, combination), smallest first.
  const std::size_t keep = std::max(1, options.refine_top);
  std::vector<std::pair<double, std::vector<const CandidateEval*>>> top;
  std::vector<const CandidateEval*> combo(3);
  GraspGeometry geometry;
  double hand_condition;
  for (const auto& a : reachable[0]) {
    for (const auto& b : reachable[1]) {
      ++result.pairs_considered;
      const double c = a.normal.dot(b.normal);
      if (c < cos_lo || c > cos_hi) continue;
      const Eigen::Vector3d sum = a.normal + b.normal;
      if (sum.norm() < 1e-9) continue;
      // The grip plane contains p_b - p_a and is nearly perpendicular to both normals, so it is
      // close to the plane spanned by the normals: p_b - p_a must lie near that plane.
      const Eigen::Vector3d across = a.normal.cross(b.normal);
      if (across.norm() < 1e-9) continue;
      const Eigen::Vector3d w = across.normalized();
      const Eigen::Vector3d ab = b.position - a.position;
      if (std::abs(ab.dot(w)) > sin_tol * ab.norm()) continue;
      ++result.pairs_kept;
      const Eigen::Vector3d wanted = -sum.normalized();
      combo[0] = &a;
      combo[1] = &b;
      grid.Query(wanted, chord, [&](int k) {
        const CandidateEval& third = reachable[2][k];
        if ((third.normal - wanted).squaredNorm() > chord2) return;
        const Eigen::Vector3d ak = third.position - a.position;
        if (std::abs(ak.dot(w)) > sin_tol * std::max(ak.norm(), (third.position - b.position).norm())) return;
        if (result.triples_evaluated >= options.max_triples) { result.complete = false; return; }
        ++result.triples_evaluated;
        combo[2] = &third;
        DiscardReason reason;
        if (!EvaluateCombination(combo, planner_options, &geometry, &hand_condition, &reason)) {
          result.discarded.Add(reason);
          return;
        }
        result.discarded.AddPassed();
        const double score = Score(geometry, planner_options);
        if (top.size() < keep || score > top.front().first) {
          top.emplace_back(score, combo);
          std::sort(top.begin(), top.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
          if (top.size() > keep) top.erase(top.begin());
        }
      });
    }
  }
  // Refinement on the full surface (only when decimated): the local planner's neighbour search.
  std::vector<std::unordered_map<int, CandidateEval>> cache(3);
  auto candidate = [&](int f, int gi, const Eigen::VectorXd& seed) -> const CandidateEval& {
    auto it = cache[f].find(gi);
    if (it != cache[f].end()) return it->second;
    CandidateEval c;
    if (lost(static_cast<std::size_t>(gi))) {
      c.grid_index = gi;
      c.reason = DiscardReason::kLostPoint;
    } else {
      c = EvaluateLocal(hand.fingers[f], world_from_palm, gi, surface.positions[gi], normals[gi], seed, planner_options);
    }
    return cache[f].emplace(gi, std::move(c)).first->second;
  };
  double best_score = -std::numeric_limits<double>::infinity();
  std::vector<CandidateEval> best;
  for (const auto& [coarse_score, coarse] : top) {
    std::vector<CandidateEval> current = {*coarse[0], *coarse[1], *coarse[2]};
    double current_score = coarse_score;
    while (result.voxel_size > 0.0) {
      std::vector<std::vector<const CandidateEval*>> lists(3);
      for (int f = 0; f < 3; ++f) {
        const int gi = current[f].grid_index;
        lists[f].push_back(&candidate(f, gi, current[f].joints));
        for (int nb : surface.topology->neighbors[gi])
          if (nb >= 0) lists[f].push_back(&candidate(f, nb, current[f].joints));
      }
      double move_score = current_score;
      std::vector<const CandidateEval*> move;
      for (const auto* a : lists[0])
        for (const auto* b : lists[1])
          for (const auto* c : lists[2]) {
            if (!a->ok || !b->ok || !c->ok) continue;
            std::vector<const CandidateEval*> trial = {a, b, c};
            DiscardReason reason;
            if (!EvaluateCombination(trial, planner_options, &geometry, &hand_condition, &reason)) continue;
            const double score = Score(geometry, planner_options);
            if (score > move_score * (1.0 + planner_options.min_relative_gain)) { move_score = score; move = trial; }
          }
      if (move.empty()) break;
      current = {*move[0], *move[1], *move[2]};
      current_score = move_score;
      ++result.refinement_moves;
    }
    if (current_score > best_score) {
      best_score = current_score;
      best = current;
    }
  }
  result.found = !best.empty();
  if (result.found) {
    result.best = MakeGrasp({&best[0], &best[1], &best[2]}, planner_options);
    std::vector<Eigen::Vector3d> p, nn;
    for (const auto& gc : result.best.contacts) { p.push_back(gc.position); nn.push_back(gc.normal); }
    result.best.wrench = EvaluateWrenchQuality(p, nn, surface.center, planner_options.wrench);
  }
  result.message = result.found ? "best acceptable triple found" : "no triple passes every criterion";
  if (!result.complete) result.message += " (stopped at max_triples)";
  result.time_ms = watch.ElapsedMs();
  return result;
}

Json GlobalSearchToJson(const GlobalSearchResult& global, const Grasp& local, const HandModel& hand) {
  Json summary = {{"found", global.found},
                  {"searched_points", global.searched_points},
                  {"voxel_size", global.voxel_size},
                  {"refinement_moves", global.refinement_moves},
                  {"complete", global.complete},
                  {"message", global.message},
                  {"reachable_points", global.reachable},
                  {"pairs_considered", global.pairs_considered},
                  {"pairs_kept", global.pairs_kept},
                  {"triples_evaluated", global.triples_evaluated},
                  {"discarded", global.discarded.ToJson()},
                  {"time_ms", global.time_ms}};
  Json json = {{"summary", summary}};
  if (!global.found) return json;
  json["best"] = GraspToJson(global.best, hand);
  Json compare = {{"local_score", local.score},
                  {"global_score", global.best.score},
                  {"score_ratio", global.best.score > 0 ? local.score / global.best.score : 0.0},
                  {"local_prism_area", local.geometry.prism_area},
                  {"global_prism_area", global.best.geometry.prism_area},
                  {"local_epsilon_l1", local.wrench.epsilon_l1},
                  {"global_epsilon_l1", global.best.wrench.epsilon_l1}};
  Json distances = Json::array();
  for (std::size_t f = 0; f < local.contacts.size() && f < global.best.contacts.size(); ++f)
    distances.push_back((local.contacts[f].position - global.best.contacts[f].position).norm());
  compare["contact_distance_m"] = distances;
  json["local_vs_global"] = compare;
  json["summary"]["score_ratio"] = compare["score_ratio"];
  return json;
}

}  // namespace fvg
