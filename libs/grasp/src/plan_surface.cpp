#include "fvg/grasp/plan_surface.h"

#include <algorithm>
#include <utility>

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
  // Starts for the restart, tried in order until one holds: the global search's best with the
  // palm kept from the sphere when it holds; else, with a palm chosen for the final surface itself
  // (rechoose_palm), that palm's global best when it holds, then that palm's initial grasp (the
  // climb restores feasibility from it); last, the first global best found.
  if (restart) {
    std::vector<std::pair<const Grasp*, const PalmSearchResult*>> starts;
    const Grasp* kept = plan.global && plan.global->found ? &plan.global->best : nullptr;
    if (kept && GraspHolds(*kept)) starts.emplace_back(kept, nullptr);
    if (starts.empty() && options.rechoose_palm) {
      std::vector<int> indices;
      plan.surface_palm = ChoosePalmForSurface(hand, plan.final_surface, options.planner, &indices);
      if (plan.surface_palm->found) {
        plan.surface_palm_global = GlobalGraspSearch(hand, plan.surface_palm->world_from_palm, plan.final_surface,
                                                     options.planner, options.global);
        const Grasp* global = plan.surface_palm_global->found ? &plan.surface_palm_global->best : nullptr;
        if (global && GraspHolds(*global)) starts.emplace_back(global, &*plan.surface_palm);
        // Its initial grasp: the contacts it was chosen for, with the joints that reach them
        // (the restart evaluates it on the surface).
        Grasp initial;
        for (std::size_t f = 0; f < indices.size(); ++f) {
          GraspContact contact;
          contact.grid_index = indices[f];
          contact.position = plan.final_surface.positions[indices[f]];
          contact.joints = plan.surface_palm->finger_solutions[f].joints;
          initial.contacts.push_back(std::move(contact));
        }
        plan.surface_palm_grasp = std::move(initial);
        starts.emplace_back(&*plan.surface_palm_grasp, &*plan.surface_palm);
        if (global && !GraspHolds(*global)) starts.emplace_back(global, &*plan.surface_palm);
      }
    }
    if (kept && !GraspHolds(*kept)) starts.emplace_back(kept, nullptr);
    // Nothing to restart from when no search found a start: the restart is recorded and the
    // local grasp's failure stays the report.
    if (starts.empty()) planner.RestartOnFinalSurface(plan.final_surface, nullptr);
    for (const auto& [start, palm] : starts)
      if (planner.RestartOnFinalSurface(plan.final_surface, start, palm)) break;
  }
  plan.planner = planner.Result();
  plan.trajectories = PlanFingerTrajectories(plan.planner, hand, options.trajectory);
  return plan;
}

}  // namespace fvg
