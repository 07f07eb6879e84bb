#pragma once
// Beyond the paper: a global search over the final surface with the local planner's criteria and
// objective, to tell how far the local optimum is from the best grasp.
//
// Three fingers: exhaustive over triples is 6000^3; pruning by normals makes it practical: for
// finger 0's point i and finger 1's point j the angle between their normals must be within
// `normal_tolerance_deg` of 120 deg, and finger 2's normal within the same tolerance of
// -(n_i + n_j)/|n_i + n_j| (the third normal of an equilateral coplanar triple), looked up in a
// hash grid of normals; and the segments between the contacts must lie within the same angle of
// the plane spanned by the first two normals (the grip plane is nearly perpendicular to every
// normal). These are heuristic pre-filters (a tolerance, not a bound); the exact criteria are then
// applied to the survivors. At ns = 6000 even the pruned search evaluates ~10^8 triples, so it
// runs coarse to fine: above `max_points` usable points the surface is decimated (one point per
// voxel, the voxel grown until at most max_points remain), the pruned search runs on those, and
// the best `refine_top` coarse triples are refined on the full surface by the local planner's
// neighbour search (the same hill climb, fvg/grasp/planner.h). `max_points` = 0 searches every
// point (exact up to the pruning). The best is the best by the objective among the final
// grasps that hold (acceptable and force closure), else among the acceptable ones.
//
// Any other number of fingers: a multi-start local search (`multi_start_heights` x
// `multi_start_yaws` initial grasps spread over the object, each climbed with the planner's
// neighbour search); a heuristic, reported as such.
#include <Eigen/Core>
#include <string>

#include "fvg/core/json.h"
#include "fvg/core/surface.h"
#include "fvg/grasp/planner.h"

namespace fvg {

struct GlobalSearchOptions {
  double normal_tolerance_deg = 20.0;
  long long max_triples = 200000000;  // stop (and say so) beyond this many exact evaluations
  int max_points = 1500;              // decimate above this many points (0: never)
  int refine_top = 8;                 // coarse triples refined on the full surface
  int multi_start_heights = 5;        // not three fingers: starting heights over the object
  int multi_start_yaws = 2;           // and palm yaws per height
  bool Check(std::string* why = nullptr) const;
};

struct GlobalSearchResult {
  bool found = false;
  bool complete = true;              // false when max_triples stopped it
  std::string method;                // "pruned exhaustive" | "pruned exhaustive + refinement" | "multi-start local search"
  Grasp best;
  std::vector<long long> reachable;  // points passing the contact criteria, per finger
  long long searched_points = 0;     // points of the (possibly decimated) exhaustive stage
  double voxel_size = 0.0;           // decimation voxel (0: none)
  int starts = 0;                    // grasps climbed from (refinement or multi-start)
  int refinement_moves = 0;
  long long pairs_considered = 0;
  long long pairs_kept = 0;
  long long triples_evaluated = 0;
  DiscardCounts discarded;           // of the triples of the exhaustive stage (sum = triples_evaluated)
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
