#include "fvg/grasp/global_search.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <unordered_map>

#include "fvg/core/error.h"
#include "fvg/core/progress.h"
#include "fvg/grasp/normals.h"
#include "neighbour_search.h"

namespace fvg {

using internal::CandidateEval;
using internal::ComboEval;
using internal::NeighbourSearch;

bool GlobalSearchOptions::Check(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(normal_tolerance_deg > 0 && normal_tolerance_deg <= 180))
    return fail("global search normal tolerance must be in (0, 180] degrees");
  if (max_points < 0 || refine_top < 0) return fail("global search max_points and refine_top must be >= 0");
  if (max_combinations < 1) return fail("global search max_combinations must be >= 1");
  if (multi_start_heights < 1 || multi_start_yaws < 1) return fail("global search multi-start counts must be >= 1");
  return true;
}

int BestByObjective(const std::vector<const Grasp*>& grasps, const LocalPlannerOptions& options) {
  (void)options;  // every objective is a score (Grasp::score), larger is better
  int best = -1;
  for (std::size_t i = 0; i < grasps.size(); ++i)
    if (grasps[i]->acceptable && (best < 0 || grasps[i]->score > grasps[best]->score)) best = static_cast<int>(i);
  return best;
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

// A passing combination of the exhaustive stage.
struct Found {
  double score;
  std::vector<const CandidateEval*> contacts;  // per finger
  std::vector<int> Indices() const {
    std::vector<int> indices;
    for (const CandidateEval* c : contacts) indices.push_back(c->grid_index);
    return indices;
  }
};

}  // namespace

GlobalSearchResult GlobalGraspSearch(const HandModel& hand, const Rigid3d& world_from_palm,
                                     const SurfaceSnapshot& surface, const LocalPlannerOptions& planner_options,
                                     const GlobalSearchOptions& options) {
  std::string why;
  Require(options.Check(&why), why);
  Require(planner_options.Check(&why), "global search: planner options: ", why);
  Stopwatch watch;
  GlobalSearchResult result;
  const std::size_t n = surface.positions.size();
  Require(surface.topology && surface.topology->size() == n, "global search: snapshot without topology");
  auto lost = [&](std::size_t i) { return !surface.states.empty() && surface.states[i] == PointState::kLost; };
  const int fingers = hand.finger_count();

  // Normals as the planner sees them.
  std::vector<Eigen::Vector3d> normals(n, Eigen::Vector3d::Zero());
  if (planner_options.use_snapshot_normals && surface.normals.size() == n) {
    for (std::size_t i = 0; i < n; ++i) normals[i] = surface.normals[i].normalized();
  } else {
    std::vector<Eigen::Vector3d> points, outward;
    std::vector<std::size_t> ids;
    for (std::size_t i = 0; i < n; ++i) {
      if (lost(i)) {
        normals[i] = surface.topology->directions[i];
        continue;
      }
      ids.push_back(i);
      points.push_back(surface.positions[i]);
      outward.push_back(surface.topology->directions[i]);
    }
    const auto estimated = EstimateOutwardNormals(points, outward, planner_options.normals);
    for (std::size_t k = 0; k < ids.size(); ++k) normals[ids[k]] = estimated[k];
  }
  NeighbourSearch search(hand, planner_options);
  search.SetPalm(world_from_palm);
  search.SetSurface(surface, &normals);

  std::vector<Grasp> finals;  // climbed (or exhaustive) results, chosen from by the objective
  auto climb_from = [&](const std::vector<int>& indices, bool restore) {
    std::vector<Eigen::VectorXd> seeds;
    for (const auto& f : hand.fingers) seeds.push_back(f.rest);
    Grasp start = search.EvaluateIndices(indices, seeds);
    NeighbourSearch::ClimbResult climb = search.Climb(start, restore, true, &result.climb_discarded);
    result.refinement_moves += climb.moves;
    ++result.starts;
    if (climb.grasp.acceptable) finals.push_back(std::move(climb.grasp));
  };

  if (fingers < 3) {
    // Two fingers have no grip plane to prune with. Multi-start: initial grasps like the planner's (fingers at their base azimuths around the
    // centre), at several heights over the object and palm yaws, each climbed.
    result.method = "multi-start local search";
    double z_low = std::numeric_limits<double>::infinity(), z_high = -z_low, radius = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      if (lost(i)) continue;
      z_low = std::min(z_low, surface.positions[i].z());
      z_high = std::max(z_high, surface.positions[i].z());
      radius = std::max(radius, (surface.positions[i] - surface.center).norm());
    }
    Require(std::isfinite(z_low), "global search: every surface point is lost");
    for (int h = 0; h < options.multi_start_heights; ++h) {
      const double t = (h + 1.0) / (options.multi_start_heights + 1.0);
      const double z = z_low + t * (z_high - z_low) - surface.center.z();
      for (int y = 0; y < options.multi_start_yaws; ++y) {
        const double yaw = 2.0 * M_PI / fingers * y / options.multi_start_yaws;
        std::vector<int> indices(fingers, -1);
        for (int f = 0; f < fingers; ++f) {
          const Eigen::Vector3d t0 = hand.fingers[f].palm_from_base.translation;
          const double azimuth = std::atan2(t0.y(), t0.x()) + yaw;
          const Eigen::Vector3d wanted = Eigen::Vector3d(radius * std::cos(azimuth), radius * std::sin(azimuth), z).normalized();
          double best = -2.0;
          for (std::size_t i = 0; i < n; ++i) {
            if (lost(i)) continue;
            const double d = surface.topology->directions[i].dot(wanted);
            if (d > best) best = d, indices[f] = static_cast<int>(i);
          }
        }
        climb_from(indices, true);
      }
    }
  } else {
    // Points of the exhaustive stage: all, or one per voxel.
    std::vector<std::size_t> usable;
    for (std::size_t i = 0; i < n; ++i)
      if (!lost(i)) usable.push_back(i);
    std::vector<std::size_t> searched = usable;
    // The pruned search grows as points^(n - 1): n fingers keep max_points^(2 / (n - 1)) points,
    // the size of the three-finger search at max_points.
    const int max_points =
        fingers == 3 ? options.max_points
                     : static_cast<int>(std::lround(options.max_points * std::pow(3.0 / fingers, 3.0)));
    if (max_points > 0 && static_cast<int>(usable.size()) > max_points) {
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
        if (static_cast<int>(kept.size()) <= max_points) {
          searched.clear();
          for (const auto& kv : kept) searched.push_back(kv.second);
          std::sort(searched.begin(), searched.end());
          result.voxel_size = voxel;
          break;
        }
      }
    }
    result.searched_points = static_cast<long long>(searched.size());
    result.method = result.voxel_size > 0.0 ? "pruned exhaustive + refinement" : "pruned exhaustive";

    // Contact criteria of every searched point for every finger (seeded at rest).
    std::vector<std::vector<CandidateEval>> reachable(fingers);
    for (int f = 0; f < fingers; ++f) {
      const FingerModel& finger = hand.fingers[f];
      const Eigen::Vector3d first_joint = world_from_palm * (finger.palm_from_base * finger.joints[0].origin);
      for (std::size_t i : searched) {
        if ((surface.positions[i] - first_joint).norm() > finger.Reach()) continue;
        CandidateEval c = search.EvaluateContact(f, static_cast<int>(i), surface.positions[i], normals[i], finger.rest);
        if (c.ok) reachable[f].push_back(std::move(c));
      }
      result.reachable.push_back(static_cast<long long>(reachable[f].size()));
    }

    // The pruning (global_search.h): in an ideal grasp of n fingers the normals lie in the grip
    // plane, any two at a multiple of 360/n deg, and they sum to zero.
    const int last = fingers - 1;
    const double tol = options.normal_tolerance_deg * M_PI / 180.0;
    const double chord = 2.0 * std::sin(0.5 * tol);
    NormalGrid grid{std::max(chord, 0.02), {}};
    for (std::size_t k = 0; k < reachable[last].size(); ++k) grid.Insert(reachable[last][k].normal, static_cast<int>(k));
    // Cosine intervals of the angle between two normals: k 360/n deg +- tol, k = 1 .. n/2.
    std::vector<std::pair<double, double>> cos_bands;
    for (int k = 1; k <= fingers / 2; ++k) {
      const double ideal = (360.0 * k / fingers) * M_PI / 180.0;
      cos_bands.emplace_back(std::cos(std::min(M_PI, ideal + tol)), std::cos(std::max(0.0, ideal - tol)));
    }
    auto angle_allowed = [&](double cosine) {
      for (const auto& [lo, hi] : cos_bands)
        if (cosine >= lo && cosine <= hi) return true;
      return false;
    };
    const double chord2 = chord * chord;
    const double sin_tol = std::sin(tol);
    auto better = [](const Found& x, const Found& y) { return x.score > y.score; };

    // The best refine_top passing combinations by the objective, worst first.
    std::vector<Found> found;
    const std::size_t keep = std::max(1, options.refine_top);
    std::vector<const CandidateEval*> combo(fingers, nullptr);
    Eigen::Vector3d plane_normal = Eigen::Vector3d::Zero();  // of fingers 0 and 1's normals
    ComboEval e;
    // Contact k within the tolerance of the plane through contact 0: its offsets to the earlier
    // contacts nearly perpendicular to the plane normal.
    auto near_plane = [&](int k) {
      const Eigen::Vector3d& p = combo[k]->position;
      double longest = 0.0;
      for (int j = 0; j < k; ++j) longest = std::max(longest, (p - combo[j]->position).norm());
      return !(std::abs((p - combo[0]->position).dot(plane_normal)) > sin_tol * longest);
    };
    auto angles_allowed = [&](const CandidateEval& c, int k) {
      for (int j = 0; j < k; ++j)
        if (!angle_allowed(combo[j]->normal.dot(c.normal))) return false;
      return true;
    };
    auto evaluate = [&]() {
      if (result.combinations_evaluated >= options.max_combinations) {
        result.complete = false;
        return;
      }
      ++result.combinations_evaluated;
      if (!search.EvaluateCombination(combo.data(), &e)) {
        result.discarded.Add(e.reason);
        return;
      }
      result.discarded.AddPassed();
      Found f{search.Score(e.geometry, e.deviation), combo};
      if (found.size() < keep || better(f, found.front())) {
        found.push_back(std::move(f));
        std::sort(found.begin(), found.end(), [&](const Found& x, const Found& y) { return better(y, x); });
        if (found.size() > keep) found.erase(found.begin());
      }
    };
    // The last finger: its normal near minus the sum of the others', looked up in the grid.
    auto choose_last = [&]() {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (int j = 0; j < last; ++j) sum += combo[j]->normal;
      if (sum.norm() < 1e-9) return;
      const Eigen::Vector3d wanted = -sum.normalized();
      grid.Query(wanted, chord, [&](int k) {
        const CandidateEval& candidate = reachable[last][k];
        if ((candidate.normal - wanted).squaredNorm() > chord2) return;
        combo[last] = &candidate;
        if (!near_plane(last)) return;
        evaluate();
      });
    };
    // Fingers 2 .. n-2 (four fingers and more): every reachable point whose normal is at an
    // allowed angle to the others' and within the tolerance of the plane.
    std::function<void(int)> choose = [&](int k) {
      if (k == last) return choose_last();
      for (const CandidateEval& candidate : reachable[k]) {
        if (std::abs(candidate.normal.dot(plane_normal)) > sin_tol || !angles_allowed(candidate, k)) continue;
        combo[k] = &candidate;
        if (near_plane(k)) choose(k + 1);
      }
    };
    for (const auto& a : reachable[0]) {
      combo[0] = &a;
      for (const auto& b : reachable[1]) {
        ++result.pairs_considered;
        if (!angle_allowed(a.normal.dot(b.normal))) continue;
        // The grip plane contains the contacts and is nearly perpendicular to every normal, so
        // it is close to the plane spanned by the first two normals.
        const Eigen::Vector3d across = a.normal.cross(b.normal);
        if (across.norm() < 1e-9) continue;
        plane_normal = across.normalized();
        combo[1] = &b;
        if (!near_plane(1)) continue;
        ++result.pairs_kept;
        choose(2);
      }
    }
    // Best first.
    std::reverse(found.begin(), found.end());
    if (result.voxel_size > 0.0) {
      // Refinement on the full surface with the planner's neighbour search.
      for (const Found& f : found) climb_from(f.Indices(), false);
    } else {
      std::vector<Eigen::VectorXd> rest;
      for (const auto& f : hand.fingers) rest.push_back(f.rest);
      for (const Found& f : found) finals.push_back(search.EvaluateIndices(f.Indices(), rest));
    }
  }

  // The best by the objective among the finals that hold (acceptable and force closure with the
  // normal error margin: a grasp to report, GraspHolds), else among the acceptable ones.
  const WrenchQualityOptions wrench = ScaledWrenchOptions(planner_options.wrench, surface);
  std::vector<const Grasp*> candidates, holding;
  for (Grasp& g : finals) {
    candidates.push_back(&g);
    if (!g.acceptable) continue;
    std::vector<Eigen::Vector3d> p, nn;
    for (const auto& gc : g.contacts) { p.push_back(gc.position); nn.push_back(gc.normal); }
    g.wrench = EvaluateWrenchQuality(p, nn, surface.center, wrench);
    if (g.wrench.robust_force_closure) holding.push_back(&g);
  }
  const int best_holding = BestByObjective(holding, planner_options);
  const int best = best_holding >= 0 ? -1 : BestByObjective(candidates, planner_options);
  result.found = best_holding >= 0 || best >= 0;
  if (result.found) result.best = best_holding >= 0 ? *holding[best_holding] : finals[best];
  result.message = result.found ? "best acceptable grasp found" : "no grasp passes every criterion";
  if (!result.complete) result.message += " (stopped at max_combinations)";
  result.time_ms = watch.ElapsedMs();
  return result;
}

}  // namespace fvg
