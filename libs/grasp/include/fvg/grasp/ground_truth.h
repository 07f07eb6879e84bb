#pragma once
// A planned grasp scored on the real object (when a ground-truth surface is known): each
// contact's gap to the true surface, and CEI / EEGI / epsilon / force closure of the grasp moved
// onto the nearest true points with the true normals there. The planner works on the visual hull
// the silhouettes allow, which contains the object but bulges over its cavities and between the
// views; a fingertip planned over such a bulge closes on air.
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "fvg/grasp/planner.h"
#include "fvg/grasp/quality.h"

namespace fvg {

// The true surface as the scoring sees it: for a query point, the closest surface point and the
// outward unit normal there (fvg_eval's MeshSurfaceQuery wraps a mesh).
struct TrueSurfacePoint {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
};
using TrueSurfaceQuery = std::function<TrueSurfacePoint(const Eigen::Vector3d&)>;

struct GroundTruthOptions {
  double on_air_gap = 0.003;  // m: a contact farther than this outside the object closes on air
  bool Check(std::string* why = nullptr) const;
};

struct GroundTruthContact {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();   // nearest true surface point
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // true outward normal there
  double gap = 0.0;          // m, |contact - point|
  double signed_gap = 0.0;   // m, > 0: the contact is outside the object (the fingertip must go on)
  double normal_error_deg = 0.0;  // planned normal against the true one
  bool on_air = false;       // signed_gap > on_air_gap
};

struct GroundTruthScore {
  std::string source;                // e.g. the mesh file
  std::vector<GroundTruthContact> contacts;
  double max_gap = 0.0;              // m, over the contacts
  int contacts_on_air = 0;
  GraspGeometry geometry;            // CEI, EEGI, outer polygon of the true points and normals
  WrenchQuality wrench;              // epsilon / force closure there (same torque origin and scale)
  Eigen::Vector3d torque_origin = Eigen::Vector3d::Zero();
  double on_air_gap = 0.0;
  // Force closure on the object and every fingertip within on_air_gap of it.
  bool Holds() const { return wrench.force_closure && contacts_on_air == 0 && max_gap <= on_air_gap; }
};

// `wrench.torque_scale` must be positive: pass the planner's (PlannerResult::torque_scale) so
// that epsilon here and on the reconstruction are on one scale.
GroundTruthScore ScoreGraspOnGroundTruth(const Grasp& grasp, const TrueSurfaceQuery& truth,
                                         const Eigen::Vector3d& torque_origin, const WrenchQualityOptions& wrench,
                                         const GroundTruthOptions& options = {});

}  // namespace fvg
