#include "fvg/eval/grasp_truth.h"

#include "fvg/core/error.h"

namespace fvg {

MeshTrueSurface::MeshTrueSurface(const TriangleMesh& mesh, std::string source)
    : distance_(std::make_shared<MeshDistance>(mesh)),
      orientation_(mesh.SignedVolume() < 0.0 ? -1.0 : 1.0),
      source_(std::move(source)) {}

TrueSurfacePoint MeshTrueSurface::Closest(const Eigen::Vector3d& p) const {
  int face = -1;
  TrueSurfacePoint q;
  q.point = distance_->ClosestPoint(p, &face);
  q.normal = orientation_ * distance_->FaceNormal(face);
  if (!(q.normal.squaredNorm() > 0.0)) {  // a degenerate triangle: the direction to the query point
    const Eigen::Vector3d d = p - q.point;
    q.normal = d.norm() > 0.0 ? Eigen::Vector3d(d.normalized()) : Eigen::Vector3d::UnitZ();
  }
  return q;
}

TrueSurfaceQuery MeshTrueSurface::Query() const {
  return [this](const Eigen::Vector3d& p) { return Closest(p); };
}

GroundTruthScore ScorePlanOnMesh(const PlannerResult& result, const MeshTrueSurface& truth,
                                 const LocalPlannerOptions& options, const GroundTruthOptions& ground_truth) {
  Require(result.torque_scale > 0.0, "ground truth: the plan has no torque scale (the planner did not finish)");
  WrenchQualityOptions wrench = options.wrench;
  wrench.torque_scale = result.torque_scale;
  GroundTruthScore score = ScoreGraspOnGroundTruth(result.grasp, truth.Query(), result.center, wrench, ground_truth);
  score.source = truth.source();
  return score;
}

}  // namespace fvg
