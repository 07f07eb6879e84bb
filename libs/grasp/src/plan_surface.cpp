#include "fvg/grasp/plan_surface.h"

#include <algorithm>

#include "fvg/core/error.h"
#include "fvg/grasp/synthetic.h"

namespace fvg {

bool SurfacePlanOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  std::string sub;
  if (!planner.Check(&sub)) return fail("planner options: " + sub);
  if (!trajectory.Check(&sub)) return fail("trajectory options: " + sub);
  if (global_search && !global.Check(&sub)) return fail(sub);
  if (replay_steps < 0) return fail("replay steps must be >= 0");
  if (!(sphere_radius >= 0.0)) return fail("the replay's sphere radius must be >= 0");
  if (!(sphere_radius_factor >= 1.0)) return fail("the replay's sphere radius factor must be >= 1");
  return true;
}

SurfacePlan PlanOnSurface(const HandModel& hand, const SurfaceSnapshot& surface, const SurfacePlanOptions& options,
                          const std::function<void(int, int)>& progress) {
  std::string why;
  Require(options.Check(&why), why);
  const double max_radius = ObjectTorqueScale(surface);
  Require(max_radius > 0.0, "the surface has no point away from its centre");
  SurfacePlan plan;
  plan.sphere_radius = options.sphere_radius > 0.0 ? options.sphere_radius : options.sphere_radius_factor * max_radius;
  Require(plan.sphere_radius >= max_radius, "the replay's sphere is smaller than the surface");
  const std::vector<SurfaceSnapshot> sequence =
      MakeCompressionSequence(surface, plan.sphere_radius, std::max(1, options.replay_steps));
  LocalGraspPlanner planner(hand, options.planner);
  planner.Initialize(sequence.front());
  Require(planner.status() != PlannerStatus::kInitialGraspUnreachable,
          "the hand cannot reach the initial grasp on the sphere (" + planner.Result().message + ")");
  for (std::size_t k = 0; k < sequence.size() && !planner.Finished(); ++k) {
    planner.Update(sequence[k]);
    if (progress) progress(static_cast<int>(k + 1), static_cast<int>(sequence.size()));
  }
  plan.final_surface = sequence.back();
  const PlannerResult& local = planner.Result();
  const bool restart = options.restart_from_global && !local.grasp.contacts.empty() && !GraspHolds(local.grasp);
  if ((options.global_search || restart) && !local.grasp.contacts.empty())
    plan.global = GlobalGraspSearch(hand, local.palm.world_from_palm, plan.final_surface, options.planner,
                                    options.global);
  // Nothing to restart from when the global search found no acceptable grasp: the restart is
  // recorded and the local grasp's failure stays the report.
  if (restart) planner.RestartOnFinalSurface(plan.final_surface, plan.global->found ? &plan.global->best : nullptr);
  plan.planner = planner.Result();
  plan.trajectories = PlanFingerTrajectories(plan.planner, hand, options.trajectory);
  return plan;
}

}  // namespace fvg
