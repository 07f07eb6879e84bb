#pragma once
// Shared between the local planner and the global search (not installed).
#include <Eigen/Core>
#include <vector>

#include "fvg/grasp/planner.h"

namespace fvg::internal {

// Result of the local kinematic index for one (finger, grid point).
struct CandidateEval {
  bool ok = false;
  DiscardReason reason = DiscardReason::kLostPoint;
  int grid_index = -1;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  Eigen::VectorXd joints;
  double condition = 0.0;
  double sigma_max = 0.0;
  double sigma_min = 0.0;
};

CandidateEval EvaluateLocal(const FingerModel& finger, const Rigid3d& world_from_palm, int grid_index,
                            const Eigen::Vector3d& position, const Eigen::Vector3d& normal,
                            const Eigen::VectorXd& seed, const LocalPlannerOptions& options);
bool EvaluateCombination(const std::vector<const CandidateEval*>& contacts, const LocalPlannerOptions& options,
                         GraspGeometry* geometry, double* hand_condition, DiscardReason* reason);
double Score(const GraspGeometry& g, const LocalPlannerOptions& o);
Grasp MakeGrasp(const std::vector<const CandidateEval*>& contacts, const LocalPlannerOptions& options);

}  // namespace fvg::internal
