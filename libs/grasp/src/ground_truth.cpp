#include "fvg/grasp/ground_truth.h"

#include <cmath>

#include "fvg/core/error.h"

namespace fvg {

bool GroundTruthOptions::Check(std::string* why) const {
  if (!(on_air_gap >= 0.0) || !std::isfinite(on_air_gap)) {
    if (why) *why = "ground truth: on_air_gap must be finite and >= 0";
    return false;
  }
  return true;
}

GroundTruthScore ScoreGraspOnGroundTruth(const Grasp& grasp, const TrueSurfaceQuery& truth,
                                         const Eigen::Vector3d& torque_origin, const WrenchQualityOptions& wrench,
                                         const GroundTruthOptions& options) {
  std::string why;
  Require(options.Check(&why), why);
  Require(static_cast<bool>(truth), "ground truth: no surface query");
  Require(grasp.contacts.size() >= 3, "ground truth: a grasp needs at least three contacts");
  GroundTruthScore score;
  score.torque_origin = torque_origin;
  score.on_air_gap = options.on_air_gap;
  std::vector<Eigen::Vector3d> points, normals;
  for (const auto& c : grasp.contacts) {
    const TrueSurfacePoint q = truth(c.position);
    Require(q.point.allFinite() && q.normal.allFinite() && q.normal.norm() > 0.5,
            "ground truth: the surface query gave no point or normal");
    GroundTruthContact t;
    t.point = q.point;
    t.normal = q.normal.normalized();
    t.gap = (c.position - q.point).norm();
    t.signed_gap = (c.position - q.point).dot(t.normal) >= 0.0 ? t.gap : -t.gap;
    const Eigen::Vector3d planned = c.normal.norm() > 0 ? Eigen::Vector3d(c.normal.normalized()) : t.normal;
    t.normal_error_deg = std::atan2(planned.cross(t.normal).norm(), planned.dot(t.normal)) * 180.0 / M_PI;
    t.on_air = t.signed_gap > options.on_air_gap;
    score.max_gap = std::max(score.max_gap, t.gap);
    score.contacts_on_air += t.on_air;
    points.push_back(t.point);
    normals.push_back(t.normal);
    score.contacts.push_back(t);
  }
  score.geometry = EvaluateGraspGeometry(points, normals);
  // The true normals carry no estimation error to tolerate.
  WrenchQualityOptions exact = wrench;
  exact.normal_margin_deg = 0.0;
  score.wrench = EvaluateWrenchQuality(points, normals, torque_origin, exact);
  return score;
}

}  // namespace fvg
