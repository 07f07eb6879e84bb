#pragma once
// Beyond the paper: a global search over the final surface with the local planner's criteria and
// objective, to tell how far the local optimum is from the best grasp.
//
// Exhaustive over the n-tuples of contacts (n fingers) is 6000^n; pruning by normals makes it
// practical, from the ideal grasp whose normals lie in the grip plane at multiples of 360/n deg
// from each other (so that they sum to zero): for finger 0's point i and finger 1's point j the
// angle between their normals must be within `normal_tolerance_deg` of a multiple k 360/n deg
// (k = 1 .. n/2; 120 deg for three fingers), and the plane they span is taken as the grip plane
// (parallel or opposed normals span none: skipped); every further finger's normal must be within
// the tolerance of that plane and at an allowed angle to each earlier one, the last finger's
// within the tolerance of minus the sum of the others' (looked up in a hash grid of normals); and
// the segments between the contacts must lie within the same angle of the plane. These are
// heuristic pre-filters (a tolerance, not a bound); the exact criteria are then applied to the
// survivors. At ns = 6000 even the pruned search evaluates ~10^8 triples, so it runs coarse to
// fine: above `max_points` usable points (n > 3 fingers: max_points (3/n)^3, as the search grows
// about as points^(n-1); 633 for four fingers) the surface is decimated (one point per voxel, the
// voxel grown until at most that many remain), the pruned search runs on those, and the best
// `refine_top` coarse combinations are refined on the full surface by the local planner's
// neighbour search (the same hill climb, fvg/grasp/planner.h). `max_points` = 0 searches every
// point (exact up to the pruning). The best is the best by the objective among the final
// grasps that hold (acceptable and force closure), else among the acceptable ones.
//
// Two fingers (no grip plane to prune with): a multi-start local search (`multi_start_heights`
// x `multi_start_yaws` initial grasps spread over the object, each climbed with the planner's
// neighbour search); a heuristic, reported as such.
#include <Eigen/Core>
#include <string>

#include "fvg/core/json.h"
#include "fvg/core/surface.h"
#include "fvg/grasp/planner.h"

namespace fvg {

struct GlobalSearchOptions {
  double normal_tolerance_deg = 20.0;
  long long max_combinations = 200000000;  // stop (and say so) beyond this many exact evaluations
  int max_points = 1500;              // decimate above this many points (three fingers; 0: never)
  int refine_top = 8;                 // coarse triples refined on the full surface
  int multi_start_heights = 5;        // two fingers: starting heights over the object
  int multi_start_yaws = 2;           // and palm yaws per height
  bool Check(std::string* why = nullptr) const;
};

struct GlobalSearchResult {
  bool found = false;
  bool complete = true;              // false when max_combinations stopped it
  std::string method;                // "pruned exhaustive" | "pruned exhaustive + refinement" | "multi-start local search"
  Grasp best;
  std::vector<long long> reachable;  // points passing the contact criteria, per finger
  long long searched_points = 0;     // points of the (possibly decimated) exhaustive stage
  double voxel_size = 0.0;           // decimation voxel (0: none)
  int starts = 0;                    // grasps climbed from (refinement or multi-start)
  int refinement_moves = 0;
  long long pairs_considered = 0;        // of fingers 0 and 1
  long long pairs_kept = 0;
  long long combinations_evaluated = 0;  // by the exact criteria
  DiscardCounts discarded;  // of the combinations of the exhaustive stage (sum = combinations_evaluated)
  DiscardCounts climb_discarded;     // of the neighbour scans of the climbs
  double time_ms = 0.0;
  std::string message;
};

GlobalSearchResult GlobalGraspSearch(const HandModel& hand, const Rigid3d& world_from_palm,
                                     const SurfaceSnapshot& surface, const LocalPlannerOptions& planner_options,
                                     const GlobalSearchOptions& options = {});

// The best of some grasps by the objective of `options` (the largest Grasp::score) over the
// acceptable ones (-1: none). The first wins ties.
int BestByObjective(const std::vector<const Grasp*>& grasps, const LocalPlannerOptions& options);

}  // namespace fvg
