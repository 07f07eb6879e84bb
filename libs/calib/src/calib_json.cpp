// The calibration results as JSON (summary.json of fvg-refine-poses, the pose_refinement block of
// fvg-run): one place for the field names of every result type of libs/calib.
#include <Eigen/Geometry>
#include <numbers>

#include "fvg/calib/bundle_adjustment.h"
#include "fvg/calib/pose_errors.h"
#include "fvg/calib/pose_refinement.h"
#include "fvg/core/json.h"

namespace fvg {

Json PoseUncertainty::ToJson() const {
  Json fractions = Json::array();
  for (int k = 0; k < 6; ++k) fractions.push_back(prior_fraction(k));
  return Json{{"computed", computed},
              {"rotation_std_deg", rotation_std_deg},
              {"center_std_m", center_std_m},
              {"conditional_rotation_std_deg", conditional_rotation_std_deg},
              {"conditional_center_std_m", conditional_center_std_m},
              {"prior_share", prior_share},
              {"prior_fraction", fractions}};
}

Json BundleSummary::ToJson() const {
  return Json{{"solved", solved},
              {"termination", termination},
              {"message", message},
              {"brief_report", brief_report},
              {"iterations", iterations},
              {"initial_cost", initial_cost},
              {"final_cost", final_cost},
              {"time_ms", time_ms},
              {"num_residual_blocks", num_residual_blocks},
              {"num_parameters", num_parameters},
              {"linear_solver", linear_solver},
              {"num_threads", num_threads},
              {"uncertainty_ms", uncertainty_ms}};
}

Json SharedOffset::ToJson() const {
  return Json{{"tilt_deg", tilt_deg()},
              {"yaw_deg", yaw_deg()},
              {"height_m", height_m()},
              {"horizontal_m", horizontal_m()},
              {"scale", scale},
              {"translation", Json::array({translation.x(), translation.y(), translation.z()})}};
}

Json PoseErrorStats::ToJson() const {
  return Json{{"rotation_mean_deg", rotation_mean_deg}, {"rotation_rms_deg", rotation_rms_deg},
              {"rotation_max_deg", rotation_max_deg},   {"center_mean_m", center_mean_m},
              {"center_rms_m", center_rms_m},           {"center_max_m", center_max_m},
              {"per_view_rotation_deg", per_view_rotation_deg}, {"per_view_center_m", per_view_center_m}};
}

Json PoseComparison::ToJson() const {
  return Json{{"absolute", absolute.ToJson()},
              {"relative_rigid", relative_rigid.ToJson()},
              {"relative_similarity", relative_similarity.ToJson()},
              {"rigid_offset", rigid_offset.ToJson()},
              {"similarity_offset", similarity_offset.ToJson()}};
}

Json StageTimes::ToJson() const {
  return Json{{"read_ms", read_ms},
              {"features_ms", features_ms},
              {"pairs_ms", pairs_ms},
              {"matching_ms", matching_ms},
              {"tracks_ms", tracks_ms},
              {"triangulation_ms", triangulation_ms},
              {"relocation_ms", relocation_ms},
              {"bundle_ms", bundle_ms},
              {"uncertainty_ms", uncertainty_ms},
              {"acceptance_ms", acceptance_ms}};
}

Json PoseRefinementSummary::ToJson() const {
  Json view_list = Json::array();
  for (const auto& v : views) {
    view_list.push_back(Json{{"features", v.features},
                             {"observations", v.observations},
                             {"status", ViewStatusName(v.status)},
                             {"refined", v.refined},
                             {"rotation_change_deg", v.rotation_change_deg},
                             {"center_change_m", v.center_change_m},
                             {"rms_before_px", v.rms_before_px},
                             {"rms_after_px", v.rms_after_px},
                             {"median_after_px", v.median_after_px},
                             {"max_after_px", v.max_after_px},
                             {"uncertainty", v.uncertainty.ToJson()},
                             {"note", v.note}});
  }
  Json pair_list = Json::array();
  for (const auto& p : pairs) {
    pair_list.push_back(Json{{"views", {p.view_a, p.view_b}},
                             {"putative", p.putative},
                             {"after_epipolar", p.after_epipolar},
                             {"after_ransac", p.after_ransac},
                             {"guided", p.guided},
                             {"guided_by_given_poses", p.guided_by_given_poses},
                             {"verified", p.verified}});
  }
  Json round_list = Json::array();
  for (const auto& r : rounds) round_list.push_back(r.ToJson());
  return Json{{"status", PoseRefinementStatusName(status)},
              {"message", message},
              {"sift_first_octave", sift_first_octave},
              {"pairs_selected", pairs_selected},
              {"pairs_matched", pairs_matched},
              {"pairs", pair_list},
              {"tracks", tracks},
              {"track_building", Json{{"components", track_building.components},
                                      {"conflicting", track_building.conflicting},
                                      {"too_short", track_building.too_short},
                                      {"kept", track_building.kept}}},
              {"keypoint_refinement", Json{{"observations", keypoint_refinement.observations},
                                           {"refined", keypoint_refinement.refined},
                                           {"rejected", keypoint_refinement.rejected},
                                           {"mean_shift_px", keypoint_refinement.mean_shift_px}}},
              {"tracks_triangulated", tracks_triangulated},
              {"table_points", table_points},
              {"observations", observations},
              {"table_constraint_used", table_constraint_used},
              {"hand_eye_estimated", hand_eye_estimated},
              {"hand_eye", Json{{"cam_from_cam_robot", fvg::ToJson(hand_eye)},
                                {"rotation_deg", RotationAngle(Eigen::Quaterniond::Identity(), hand_eye.rotation) * (180.0 / std::numbers::pi)},
                                {"translation_m", hand_eye.translation.norm()}}},
              {"table_tilt_before_deg", table_tilt_before_deg},
              {"table_height_before_m", table_height_before_m},
              {"rms_before_px", rms_before_px},
              {"rms_after_px", rms_after_px},
              {"rms_before_unconstrained_px", rms_before_unconstrained_px},
              {"error_quantiles_before_px", error_quantiles_before_px},
              {"error_quantiles_after_px", error_quantiles_after_px},
              {"solver", final_solve.ToJson()},
              {"rounds", round_list},
              {"outlier_thresholds_px", outlier_thresholds_px},
              {"views_not_observable", views_not_observable},
              {"views", view_list},
              {"time_ms", time_ms},
              {"stages", stages.ToJson()}};
}

}  // namespace fvg
