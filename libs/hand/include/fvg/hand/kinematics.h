#pragma once
// Forward kinematics, fingertip Jacobians, inverse kinematics by CLIK (closed-loop inverse
// kinematics with the Jacobian transpose, Sciavicco-Siciliano), condition numbers by SVD, and
// the palm-pose rule. Positions are in the world frame given world_from_palm.
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "fvg/core/rigid3.h"
#include "fvg/hand/hand.h"

namespace fvg {

// Fingertip position of `finger` at joints q.
Eigen::Vector3d FingertipPosition(const FingerModel& finger, const Rigid3d& world_from_palm,
                                  const Eigen::VectorXd& q);
// Positions of every joint and then the fingertip (dof + 1 points): a drawable skeleton.
std::vector<Eigen::Vector3d> FingerSkeleton(const FingerModel& finger, const Rigid3d& world_from_palm,
                                            const Eigen::VectorXd& q);
// Positional Jacobian (3 x dof) d tip / d q; optionally also the tip position.
Eigen::MatrixXd FingertipJacobian(const FingerModel& finger, const Rigid3d& world_from_palm,
                                  const Eigen::VectorXd& q, Eigen::Vector3d* tip = nullptr);

// Condition number sigma_max / sigma_min by SVD (Eigen::JacobiSVD); +inf when sigma_min ~ 0.
// For a wide matrix (dof > 3) it is taken over the 3 non-trivial singular values.
double ConditionNumber(const Eigen::MatrixXd& jacobian);
// The singular values, largest first (Eigen's JacobiSVD; fixed size for 3 x 3).
Eigen::VectorXd SingularValues(const Eigen::MatrixXd& matrix);
// Hand Jacobian condition: of the block-diagonal stack of the finger Jacobians, i.e.
// max over fingers of sigma_max / min over fingers of sigma_min.
double HandConditionNumber(const std::vector<Eigen::MatrixXd>& finger_jacobians);

struct ClikOptions {
  // Update q += gain * alpha * J^T e. With adaptive_step, alpha = <e, J J^T e> / |J J^T e|^2
  // (the error-optimal step along J^T e, Buss 2004) and gain in (0, 1]; otherwise alpha = 1 and
  // gain is the classical CLIK gain K (1/m^2 units; K * dt of the continuous scheme).
  double gain = 1.0;
  bool adaptive_step = true;
  int max_iterations = 400;
  double tolerance = 1e-4;       // metres: converged when |x_d - x(q)| < tolerance
  double max_step = 0.3;         // radians: |delta q|_inf per iteration is clipped to this
  bool Check(std::string* why = nullptr) const;
};

enum class IkStatus { kConverged, kNotConverged, kJointLimits };
const char* ToString(IkStatus status);

struct IkResult {
  IkStatus status = IkStatus::kNotConverged;
  Eigen::VectorXd joints;
  double error = 0.0;        // metres, final |x_d - x(q)|
  int iterations = 0;
  double condition = 0.0;    // finger Jacobian condition at the solution
  bool ok() const { return status == IkStatus::kConverged; }
};

// CLIK from `seed`; joint limits are checked on the converged solution (status kJointLimits
// when violated), as the paper's local kinematic index does.
IkResult SolveFingerIk(const FingerModel& finger, const Rigid3d& world_from_palm,
                       const Eigen::Vector3d& target, const Eigen::VectorXd& seed,
                       const ClikOptions& options = {});

// Palm-pose rule (docs/hand.md): the palm is horizontal, its normal (+z) pointing up, its centre
// on the vertical through the object centre c, rotated by `yaw` about the vertical; the height
// h above c is the value in [min_height, max_height] (sampled every `height_step`) at which every
// finger reaches its contact within limits and the worst finger condition number is smallest.
struct PalmSearchOptions {
  double min_height = 0.0;
  double max_height = 0.5;
  double height_step = 0.0025;
  bool Check(std::string* why = nullptr) const;
};

struct PalmSearchResult {
  bool found = false;
  bool accepted = false;                 // the chosen height also passed the caller's test (ChoosePalmPose's accept)
  Rigid3d world_from_palm;
  double height = 0.0;                   // above the centre
  double worst_condition = 0.0;          // at the chosen height
  std::vector<IkResult> finger_solutions;
  int heights_tried = 0;
  int heights_feasible = 0;
  int heights_accepted = 0;
  std::string message;
};

// `contacts[i]` is the target of finger i (world). Returns found = false with a message when no
// sampled height makes every contact reachable. `accept(finger, world_from_palm, solution)`, when
// given, is a further test of each finger's solution (the planner's: approach side, link
// collisions with the surface); heights where every finger passes it are preferred, and only
// when there is none is the best merely reachable height taken (accepted = false).
using PalmContactTest = std::function<bool(int finger, const Rigid3d& world_from_palm, const IkResult& solution)>;
PalmSearchResult ChoosePalmPose(const HandModel& hand, const Eigen::Vector3d& center, double yaw,
                                const std::vector<Eigen::Vector3d>& contacts,
                                const ClikOptions& ik = {}, const PalmSearchOptions& options = {},
                                const PalmContactTest& accept = {});

Rigid3d PalmPoseAt(const Eigen::Vector3d& center, double yaw, double height);

}  // namespace fvg
