#pragma once
// Every fvg_grasp result as JSON, in one place: grasp.json (fvg-plan, fvg-run), its blocks
// (criteria, objective, wrench, global search, ground truth), trajectories.json, and the short
// grasp summary of the apps' summary.json. docs/planner.md describes the keys.
#include "fvg/core/json.h"
#include "fvg/grasp/global_search.h"
#include "fvg/grasp/ground_truth.h"
#include "fvg/grasp/planner.h"
#include "fvg/grasp/trajectory.h"

namespace fvg {

Json DiscardCountsToJson(const DiscardCounts& counts);  // {reason: count, ..., passed, evaluated}
// Every criterion of GraspCriteria() for `grasp`: [{name, scope, what, unit, enabled, test,
// threshold, value, passed}] (passed null where the value was not reached).
Json CriteriaToJson(const Grasp& grasp, const LocalPlannerOptions& options, const HandModel& hand);
Json PlannerOptionsToJson(const LocalPlannerOptions& options);
// A grasp: contacts (position, normal, joints, ...), indices, objective values, every criterion
// with its threshold and recorded value, epsilon and force closure.
Json GraspToJson(const Grasp& grasp, const HandModel& hand, const LocalPlannerOptions& options);
// grasp.json: the documented keys (docs/planner.md) at the top (status, contacts, cei_deg, eegi_deg, prism_area,
// epsilon_l1, force_closure) plus the planner's options, the torque scale, palm, initial grasp,
// discard counts and times.
Json PlannerResultToJson(const PlannerResult& result, const HandModel& hand, const LocalPlannerOptions& options);
// {"summary": {...}, "best": grasp, "local_vs_global": {...}}
Json GlobalSearchToJson(const GlobalSearchResult& global, const Grasp& local, const HandModel& hand,
                        const LocalPlannerOptions& options);
Json GroundTruthToJson(const GroundTruthScore& score);
Json TrajectoriesToJson(const std::vector<FingerTrajectory>& trajectories, const TrajectoryOptions& options);
// The few figures an app's summary.json carries: status, objective, CEI, EEGI, prism area,
// epsilon, force closure.
Json GraspSummaryJson(const PlannerResult& result, const LocalPlannerOptions& options);

}  // namespace fvg
