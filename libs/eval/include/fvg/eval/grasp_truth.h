#pragma once
// A ground-truth mesh as the true surface of fvg_grasp's grasp scoring (fvg/grasp/ground_truth.h):
// the closest point by CGAL's AABB tree (MeshDistance) and the outward normal of its triangle.
#include <memory>
#include <string>

#include "fvg/eval/metrics.h"
#include "fvg/grasp/ground_truth.h"
#include "fvg/io/mesh_io.h"

namespace fvg {

class MeshTrueSurface {
 public:
  // Throws fvg::Error for an empty mesh. Triangles are taken as counter-clockwise from outside,
  // or all flipped when the mesh's signed volume is negative (inside out).
  explicit MeshTrueSurface(const TriangleMesh& mesh, std::string source = "");
  TrueSurfacePoint Closest(const Eigen::Vector3d& p) const;
  TrueSurfaceQuery Query() const;  // valid while this object lives
  const std::string& source() const { return source_; }

 private:
  std::shared_ptr<MeshDistance> distance_;
  double orientation_ = 1.0;
  std::string source_;
};

// ScoreGraspOnGroundTruth of a planner result on `truth` (torque origin and scale of the plan).
GroundTruthScore ScorePlanOnMesh(const PlannerResult& result, const MeshTrueSurface& truth,
                                 const LocalPlannerOptions& options, const GroundTruthOptions& ground_truth = {});

}  // namespace fvg
