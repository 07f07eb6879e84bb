#include "fvg/grasp/grasp_json.h"

#include <cmath>

namespace fvg {
namespace {

constexpr double kDeg = M_PI / 180.0;

Json Number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

Json Points(const std::vector<Eigen::Vector3d>& v) {
  Json a = Json::array();
  for (const auto& p : v) a.push_back(ToJson(p));
  return a;
}

Json WrenchToJson(const WrenchQuality& w) {
  return {{"epsilon_l1", w.epsilon_l1},
          {"force_closure", w.force_closure},
          {"robust_force_closure", w.robust_force_closure},
          {"normal_margin_deg", w.normal_margin_deg},
          {"hull_facets", w.hull_facets},
          {"torque_scale_m", w.torque_scale},
          {"message", w.message}};
}

}  // namespace

Json CriteriaToJson(const Grasp& grasp, const LocalPlannerOptions& options, const HandModel& hand) {
  Json list = Json::array();
  for (const GraspCriterion& c : GraspCriteria()) {
    const bool enabled = c.enabled(options, hand);
    const double value = c.recorded(grasp);
    const double limit = c.threshold(options);
    const char* test = c.test == CriterionTest::kAtMost ? "<=" : c.test == CriterionTest::kBelow ? "<"
                       : c.test == CriterionTest::kAtLeast ? ">=" : ">";
    list.push_back({{"name", c.name},
                    {"scope", c.scope == CriterionScope::kContact ? "contact" : "combination"},
                    {"what", c.what},
                    {"unit", c.unit},
                    {"enabled", enabled},
                    {"test", test},
                    {"threshold", Number(limit)},
                    {"value", Number(value)},
                    // Not reached (an earlier criterion failed): no value, no verdict.
                    {"passed", enabled && !std::isnan(value) ? Json(c.Passes(value, limit)) : Json(nullptr)}});
  }
  return list;
}

Json DiscardCountsToJson(const DiscardCounts& counts) {
  Json json = Json::object();
  for (const GraspCriterion& c : GraspCriteria()) json[c.name] = counts[c.reason];
  json["passed"] = counts.passed;
  json["evaluated"] = counts.evaluated;
  return json;
}

Json PlannerOptionsToJson(const LocalPlannerOptions& o) {
  return {{"objective", ToString(o.objective)},
          {"lexicographic_margin", o.lexicographic_margin},
          {"penalty_weight", o.penalty_weight},
          {"max_cei_deg", o.max_cei_deg},
          {"max_eegi_deg", o.max_eegi_deg},
          {"safety_distance", o.safety_distance},
          {"max_finger_condition", o.max_finger_condition},
          {"max_hand_condition", o.max_hand_condition},
          {"require_outside_approach", o.require_outside_approach},
          {"check_link_collisions", o.check_link_collisions},
          {"min_contact_height", Number(o.min_contact_height)},
          {"restore_feasibility", o.restore_feasibility},
          {"use_snapshot_normals", o.use_snapshot_normals},
          {"friction", o.wrench.friction},
          {"cone_edges", o.wrench.cone_edges}};
}

Json GraspToJson(const Grasp& grasp, const HandModel& hand, const LocalPlannerOptions& options) {
  Json contacts = Json::array();
  for (std::size_t i = 0; i < grasp.contacts.size(); ++i) {
    const auto& c = grasp.contacts[i];
    Json joints = Json::array(), joints_deg = Json::array();
    for (int k = 0; k < c.joints.size(); ++k) {
      joints.push_back(c.joints[k]);
      joints_deg.push_back(c.joints[k] / kDeg);
    }
    contacts.push_back({{"finger", i < hand.fingers.size() ? hand.fingers[i].name : std::to_string(i)},
                        {"grid_index", c.grid_index},
                        {"position", ToJson(c.position)},
                        {"normal", ToJson(c.normal)},
                        {"joints", joints},
                        {"joints_deg", joints_deg},
                        {"finger_condition", Number(c.finger_condition)},
                        {"link_surface_clearance_m", Number(c.link_surface_clearance)}});
  }
  Json prism = Json::array();
  for (const auto& v : grasp.geometry.prism_vertices) prism.push_back(ToJson(v));
  return {{"contacts", contacts},
          {"acceptable", grasp.acceptable},
          {"rejection", grasp.rejection ? Json(ToString(*grasp.rejection)) : Json(nullptr)},
          {"snapshot_iteration", grasp.snapshot_iteration},
          {"degenerate", grasp.geometry.degenerate},
          {"cei_deg", grasp.geometry.cei_deg},
          {"eegi_deg", grasp.geometry.eegi_deg},
          {"force_deviation", grasp.deviation},
          {"prism_area", grasp.geometry.prism_area},
          {"prism_bounded", grasp.geometry.prism_bounded},
          {"prism_vertices", prism},
          {"grip_plane_normal", ToJson(grasp.geometry.plane_normal)},
          {"objective_value", grasp.score},
          {"min_fingertip_distance_m", Number(grasp.min_fingertip_distance)},
          {"link_clearance_m", Number(grasp.link_clearance)},
          {"hand_condition", Number(grasp.hand_condition)},
          {"criteria", CriteriaToJson(grasp, options, hand)},
          {"epsilon_l1", grasp.wrench.epsilon_l1},
          {"force_closure", grasp.wrench.force_closure},
          {"wrench", WrenchToJson(grasp.wrench)}};
}

Json PlannerResultToJson(const PlannerResult& result, const HandModel& hand, const LocalPlannerOptions& options) {
  Json json = GraspToJson(result.grasp, hand, options);
  json["status"] = ToString(result.status);
  json["message"] = result.message;
  json["objective"] = ToString(options.objective);
  json["planner"] = PlannerOptionsToJson(options);
  json["hand"] = hand.name;
  json["fingers"] = hand.finger_count();
  json["torque"] = {{"origin", ToJson(result.center)},
                    {"scale_m", result.torque_scale},
                    {"rule", options.wrench.torque_scale > 0
                                 ? "given (LocalPlannerOptions::wrench.torque_scale)"
                                 : "largest distance from the centre to the surface the grasp is on (one length "
                                   "per object, as GraspIt!'s max radius)"}};
  json["palm"] = {{"world_from_palm", ToJson(result.palm.world_from_palm)},
                  {"height_above_center", result.palm.height},
                  {"worst_finger_condition", Number(result.palm.worst_condition)}};
  json["center"] = ToJson(result.center);
  json["initial_grasp"] = GraspToJson(result.initial_grasp, hand, options);
  json["source"] = ToString(result.source);
  if (result.restart) {
    const RestartRecord& r = *result.restart;
    json["restart"] = {{"reason", r.reason},
                       {"found", r.found},
                       {"start_indices", r.start},
                       {"moves", r.moves},
                       {"ik_solves", r.ik_solves},
                       {"discarded", DiscardCountsToJson(r.discarded)},
                       {"time_ms", r.time_ms},
                       {"palm_rechosen", r.palm_rechosen},
                       {"local_palm", ToJson(r.local_palm)},
                       {"local_grasp", GraspToJson(r.local_grasp, hand, options)}};
  }
  json["dropped_at_iteration"] = result.dropped_at_iteration >= 0 ? Json(result.dropped_at_iteration) : Json(nullptr);
  json["last_acceptable_iteration"] =
      result.last_acceptable_iteration >= 0 ? Json(result.last_acceptable_iteration) : Json(nullptr);
  json["discarded"] = DiscardCountsToJson(result.discarded);
  json["snapshots"] = result.snapshots;
  json["moves"] = result.moves;
  json["targets"] = static_cast<long long>(result.targets.size());
  json["ik_solves"] = result.ik_solves;
  json["planning_time_ms"] = result.total_time_ms;
  return json;
}

Json GlobalSearchToJson(const GlobalSearchResult& global, const Grasp& local, const HandModel& hand,
                        const LocalPlannerOptions& options) {
  Json summary = {{"found", global.found},
                  {"method", global.method},
                  {"searched_points", global.searched_points},
                  {"voxel_size", global.voxel_size},
                  {"starts", global.starts},
                  {"refinement_moves", global.refinement_moves},
                  {"complete", global.complete},
                  {"message", global.message},
                  {"reachable_points", global.reachable},
                  {"pairs_considered", global.pairs_considered},
                  {"pairs_kept", global.pairs_kept},
                  {"combinations_evaluated", global.combinations_evaluated},
                  {"discarded", DiscardCountsToJson(global.discarded)},
                  {"climb_discarded", DiscardCountsToJson(global.climb_discarded)},
                  {"time_ms", global.time_ms}};
  Json json = {{"summary", summary}};
  if (!global.found) return json;
  json["best"] = GraspToJson(global.best, hand, options);
  const double eg = global.best.wrench.epsilon_l1, el = local.wrench.epsilon_l1;
  Json compare = {{"local_force_deviation", local.deviation},
                  {"global_force_deviation", global.best.deviation},
                  {"local_prism_area", local.geometry.prism_area},
                  {"global_prism_area", global.best.geometry.prism_area},
                  {"local_objective_value", local.score},
                  {"global_objective_value", global.best.score},
                  {"local_epsilon_l1", el},
                  {"global_epsilon_l1", eg},
                  {"epsilon_ratio", eg > 0 ? Json(el / eg) : Json(nullptr)},
                  {"local_is_best", BestByObjective({&local, &global.best}, options) == 0}};
  Json distances = Json::array();
  for (std::size_t f = 0; f < local.contacts.size() && f < global.best.contacts.size(); ++f)
    distances.push_back((local.contacts[f].position - global.best.contacts[f].position).norm());
  compare["contact_distance_m"] = distances;
  json["local_vs_global"] = compare;
  json["summary"]["epsilon_ratio"] = compare["epsilon_ratio"];
  return json;
}

Json GroundTruthToJson(const GroundTruthScore& score) {
  // A pad that misses has no gap: null.
  auto mm = [](double m) { return std::isfinite(m) ? Json(1e3 * m) : Json(nullptr); };
  Json contacts = Json::array();
  for (const auto& c : score.contacts)
    contacts.push_back({{"cast", ToString(c.cast)},
                        {"pad_radius_mm", 1e3 * c.pad_radius},
                        {"true_point", ToJson(c.point)},
                        {"true_normal", ToJson(c.normal)},
                        {"pad_center", c.cast == PadCast::kTouches ? ToJson(c.pad_center) : Json(nullptr)},
                        {"gap_mm", mm(c.gap)},
                        {"signed_gap_mm", mm(c.signed_gap)},
                        {"normal_error_deg", c.normal_error_deg},
                        {"on_air", c.on_air},
                        {"cast_steps", c.cast_steps},
                        {"nearest_point", ToJson(c.nearest_point)},
                        {"nearest_normal", ToJson(c.nearest_normal)},
                        {"nearest_gap_mm", 1e3 * c.nearest_gap},
                        {"nearest_signed_gap_mm", 1e3 * c.nearest_signed_gap},
                        {"nearest_normal_error_deg", c.nearest_normal_error_deg}});
  const GroundTruthModelScore& n = score.nearest;
  return {{"source", score.source},
          {"model", "pad_cast"},
          {"model_description",
           "each fingertip pad, a sphere of the finger's link radius centred at contact + r n as planned, closes "
           "along -n from delta_f back until it touches the object; the contact is the touching point, its normal "
           "the direction from there to the pad's centre; gap = the travel beyond the planned contact"},
          {"approach_distance_mm", 1e3 * score.approach_distance},
          {"max_travel_mm", 1e3 * score.max_travel},
          {"contacts", contacts},
          {"max_gap_mm", mm(score.max_gap)},
          {"contacts_on_air", score.contacts_on_air},
          {"on_air_gap_mm", 1e3 * score.on_air_gap},
          {"cei_deg", score.geometry.cei_deg},
          {"eegi_deg", score.geometry.eegi_deg},
          {"prism_area", score.geometry.prism_area},
          {"epsilon_l1", score.wrench.epsilon_l1},
          {"force_closure", score.wrench.force_closure},
          {"torque_origin", ToJson(score.torque_origin)},
          {"torque_scale_m", score.wrench.torque_scale},
          {"holds", score.Holds()},
          {"nearest_point",
           {{"description", "each planned contact moved to the nearest true point, with that face's normal"},
            {"max_gap_mm", 1e3 * n.max_gap},
            {"contacts_on_air", n.contacts_on_air},
            {"cei_deg", n.geometry.cei_deg},
            {"eegi_deg", n.geometry.eegi_deg},
            {"epsilon_l1", n.wrench.epsilon_l1},
            {"force_closure", n.wrench.force_closure}}}};
}

Json TrajectoriesToJson(const std::vector<FingerTrajectory>& trajectories, const TrajectoryOptions& options) {
  Json fingers = Json::array();
  for (const auto& t : trajectories) {
    fingers.push_back({{"finger", t.finger},
                       {"via_points", Points(t.via_points)},
                       {"via_normals", Points(t.via_normals)},
                       {"via_snapshot", t.via_snapshot},
                       {"filtered_path", Points(t.filtered)},
                       {"floating_path", Points(t.floating)},
                       {"approach", Points(t.approach)},
                       {"path", Points(t.Path())},
                       {"closes_on_surface", t.closes_on_surface}});
  }
  return {{"format", "fvg-trajectories"},
          {"version", 2},
          {"floating_distance", options.floating_distance},
          {"smoothing_half_window", options.smoothing_half_window},
          {"approach_steps", options.approach_steps},
          {"fingers", fingers}};
}

Json GraspSummaryJson(const PlannerResult& result, const LocalPlannerOptions& options) {
  const Grasp& g = result.grasp;
  return {{"status", ToString(result.status)},
          {"source", ToString(result.source)},
          {"objective", ToString(options.objective)},
          {"acceptable", g.acceptable},
          {"cei_deg", g.geometry.cei_deg},
          {"eegi_deg", g.geometry.eegi_deg},
          {"prism_area", g.geometry.prism_area},
          {"epsilon_l1", g.wrench.epsilon_l1},
          {"force_closure", g.wrench.force_closure},
          {"torque_scale_m", result.torque_scale}};
}

}  // namespace fvg
