#pragma once
// A ground-truth mesh as the true surface of fvg_grasp's grasp scoring (fvg/grasp/ground_truth.h):
// the closest point by CGAL's AABB tree (MeshDistance), the outward normal of its triangle, and the
// side of the query point by the angle-weighted pseudo-normal of the closest feature (face, edge or
// vertex; Baerentzen and Aanaes 2005), which is right also where a face's own normal points away
// from the query point (a thin rim, a box's edge).
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "fvg/eval/metrics.h"
#include "fvg/grasp/ground_truth.h"
#include "fvg/grasp/trajectory.h"
#include "fvg/hand/hand.h"
#include "fvg/io/mesh_io.h"

namespace fvg {

class MeshTrueSurface {
 public:
  // Throws fvg::Error for an empty mesh. Triangles are taken as counter-clockwise from outside,
  // or all flipped when the mesh's signed volume is negative (inside out). Vertices at the same
  // position are one vertex for the pseudo-normals (seams of textured meshes).
  explicit MeshTrueSurface(const TriangleMesh& mesh, std::string source = "");
  TrueSurfacePoint Closest(const Eigen::Vector3d& p) const;
  TrueSurfaceQuery Query() const;  // valid while this object lives
  const std::string& source() const { return source_; }

 private:
  Eigen::Vector3d PseudoNormal(int face, const Eigen::Vector3d& point) const;

  std::shared_ptr<MeshDistance> distance_;
  double orientation_ = 1.0;
  std::string source_;
  std::vector<std::array<int, 3>> faces_;        // welded vertex indices
  std::vector<Eigen::Vector3d> vertices_;        // welded
  std::vector<Eigen::Vector3d> face_normals_;    // outward, unit (zero for a degenerate triangle)
  std::vector<std::array<double, 3>> face_angles_;  // interior angle at each corner
  std::vector<std::vector<int>> vertex_faces_;   // faces around each welded vertex
};

// The pad model of ScoreGraspOnGroundTruth for a planner result on `truth`: torque origin and
// scale of the plan, each finger's pad radius from the hand (FingerModel::link_radius), the cast
// starting delta_f back (the trajectory's final approach). `ground_truth`'s pad radii and
// approach distance are replaced by these.
GroundTruthScore ScorePlanOnMesh(const PlannerResult& result, const MeshTrueSurface& truth, const HandModel& hand,
                                 const LocalPlannerOptions& options, const TrajectoryOptions& trajectory,
                                 GroundTruthOptions ground_truth = {});

}  // namespace fvg
