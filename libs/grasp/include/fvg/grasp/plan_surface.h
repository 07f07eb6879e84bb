#pragma once
// Planning on a finished surface (fvg-plan, fvg-eval): the method's planner needs the
// compression's sequence of snapshots, so the compression is replayed from a sphere around the
// surface down to it (MakeCompressionSequence), the planner runs on every snapshot, then,
// optionally, the global search on the final surface, a restart of the planner from the global
// search's best grasp when the local grasp does not hold there, and the finger trajectories.
#include <functional>
#include <optional>
#include <vector>

#include "fvg/core/surface.h"
#include "fvg/grasp/global_search.h"
#include "fvg/grasp/planner.h"
#include "fvg/grasp/trajectory.h"

namespace fvg {

struct SurfacePlanOptions {
  LocalPlannerOptions planner;
  TrajectoryOptions trajectory;
  int replay_steps = 20;            // snapshots from the sphere to the surface (0: the sphere, then the surface)
  double sphere_radius = 0.0;       // replay's initial sphere; 0: sphere_radius_factor x the largest surface radius
  double sphere_radius_factor = 1.15;
  bool global_search = true;
  GlobalSearchOptions global;
  // Beyond the paper: when the local grasp does not hold on the final surface (GraspHolds:
  // a criterion fails, or it is not force closure), the global
  // search runs (even with global_search off) and the planner climbs again there from its best
  // grasp (LocalGraspPlanner::RestartOnFinalSurface); PlannerResult::source says which search
  // produced the reported grasp.
  bool restart_from_global = true;
  // And when the global search with the palm kept from the sphere finds nothing that holds, the
  // restart tries a palm chosen for the final surface (ChoosePalmForSurface): from its global
  // search's best, then from its initial grasp (RestartRecord::palm_rechosen says when that palm
  // was used).
  bool rechoose_palm = true;
  bool Check(std::string* why = nullptr) const;
};

struct SurfacePlan {
  PlannerResult planner;
  std::vector<FingerTrajectory> trajectories;
  std::optional<GlobalSearchResult> global;
  double sphere_radius = 0.0;
  SurfaceSnapshot final_surface;  // the last snapshot of the replay (the input surface)
  // When the restart looked for a palm for the final surface (SurfacePlanOptions::rechoose_palm):
  // that palm and the global search with it.
  std::optional<PalmSearchResult> surface_palm;
  std::optional<GlobalSearchResult> surface_palm_global;
  std::optional<Grasp> surface_palm_grasp;  // that palm's initial grasp on the final surface
};

// Throws fvg::Error when the surface has no usable point or the hand cannot reach the initial
// grasp on the sphere. `progress(done, total)` after each snapshot, when given.
SurfacePlan PlanOnSurface(const HandModel& hand, const SurfaceSnapshot& surface, const SurfacePlanOptions& options,
                          const std::function<void(int, int)>& progress = {});

}  // namespace fvg
