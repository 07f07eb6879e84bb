#include "fvg/hand/kinematics.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <boost/container/small_vector.hpp>
#include <cmath>
#include <limits>

#include "fvg/core/error.h"

namespace fvg {
namespace {

// Walks the chain: joint positions and world axes, then the tip. The planner walks chains
// for every IK iteration of every candidate contact: the points stay off the heap for the usual
// few joints.
struct ChainState {
  boost::container::small_vector<Eigen::Vector3d, 8> joint_positions;
  boost::container::small_vector<Eigen::Vector3d, 8> joint_axes;
  Eigen::Vector3d tip;
};

ChainState WalkChain(const FingerModel& finger, const Rigid3d& world_from_palm, const Eigen::VectorXd& q) {
  if (q.size() != finger.dof()) throw Error("finger \"" + finger.name + "\": joint vector has the wrong size");
  ChainState state;
  Eigen::Matrix3d rotation = (world_from_palm.rotation * finger.palm_from_base.rotation).toRotationMatrix();
  Eigen::Vector3d position = world_from_palm * finger.palm_from_base.translation;
  for (int i = 0; i < finger.dof(); ++i) {
    const RevoluteJoint& joint = finger.joints[i];
    position += rotation * joint.origin;
    const Eigen::Vector3d axis = rotation * joint.axis;
    state.joint_positions.push_back(position);
    state.joint_axes.push_back(axis);
    rotation = rotation * Eigen::AngleAxisd(q[i], joint.axis).toRotationMatrix();
  }
  state.tip = position + rotation * finger.tip;
  return state;
}

}  // namespace

Eigen::Vector3d FingertipPosition(const FingerModel& finger, const Rigid3d& world_from_palm,
                                  const Eigen::VectorXd& q) {
  return WalkChain(finger, world_from_palm, q).tip;
}

std::vector<Eigen::Vector3d> FingerSkeleton(const FingerModel& finger, const Rigid3d& world_from_palm,
                                            const Eigen::VectorXd& q) {
  ChainState state = WalkChain(finger, world_from_palm, q);
  std::vector<Eigen::Vector3d> points = {world_from_palm * finger.palm_from_base.translation};
  for (const auto& p : state.joint_positions) {
    if ((p - points.back()).norm() > 1e-12) points.push_back(p);
  }
  points.push_back(state.tip);
  return points;
}

Eigen::MatrixXd FingertipJacobian(const FingerModel& finger, const Rigid3d& world_from_palm,
                                  const Eigen::VectorXd& q, Eigen::Vector3d* tip) {
  const ChainState state = WalkChain(finger, world_from_palm, q);
  Eigen::MatrixXd jacobian(3, finger.dof());
  for (int i = 0; i < finger.dof(); ++i) {
    jacobian.col(i) = state.joint_axes[i].cross(state.tip - state.joint_positions[i]);
  }
  if (tip) *tip = state.tip;
  return jacobian;
}

Eigen::VectorXd SingularValues(const Eigen::MatrixXd& matrix) {
  // A 3 x 3 Jacobian (three joints) in fixed size: the same Jacobi sweeps without the heap.
  if (matrix.rows() == 3 && matrix.cols() == 3) return Eigen::JacobiSVD<Eigen::Matrix3d>(Eigen::Matrix3d(matrix)).singularValues();
  return Eigen::JacobiSVD<Eigen::MatrixXd>(matrix).singularValues();
}

double ConditionNumber(const Eigen::MatrixXd& jacobian) {
  const Eigen::VectorXd s = SingularValues(jacobian);
  const int rank_slots = static_cast<int>(std::min(jacobian.rows(), jacobian.cols()));
  if (rank_slots == 0) return std::numeric_limits<double>::infinity();
  const double smallest = s[rank_slots - 1];
  if (smallest <= 1e-12 * std::max(1.0, s[0])) return std::numeric_limits<double>::infinity();
  return s[0] / smallest;
}

double HandConditionNumber(const std::vector<Eigen::MatrixXd>& finger_jacobians) {
  double largest = 0.0;
  double smallest = std::numeric_limits<double>::infinity();
  for (const auto& j : finger_jacobians) {
    const Eigen::VectorXd s = SingularValues(j);
    const int slots = static_cast<int>(std::min(j.rows(), j.cols()));
    if (slots == 0) continue;
    largest = std::max(largest, s[0]);
    smallest = std::min(smallest, s[slots - 1]);
  }
  if (!(smallest > 1e-12)) return std::numeric_limits<double>::infinity();
  return largest / smallest;
}

bool ClikOptions::Check(std::string* why) const {
  auto fail = [&](const char* m) { if (why) *why = m; return false; };
  if (!(gain > 0.0)) return fail("CLIK gain must be positive");
  if (adaptive_step && gain > 1.0) return fail("CLIK gain must be in (0, 1] with the adaptive step");
  if (max_iterations < 1) return fail("CLIK max_iterations must be >= 1");
  if (!(tolerance > 0.0)) return fail("CLIK tolerance must be positive");
  if (!(max_step > 0.0)) return fail("CLIK max_step must be positive");
  return true;
}

const char* ToString(IkStatus status) {
  switch (status) {
    case IkStatus::kConverged: return "converged";
    case IkStatus::kNotConverged: return "not_converged";
    case IkStatus::kJointLimits: return "joint_limits";
  }
  return "unknown";
}

IkResult SolveFingerIk(const FingerModel& finger, const Rigid3d& world_from_palm,
                       const Eigen::Vector3d& target, const Eigen::VectorXd& seed,
                       const ClikOptions& options) {
  IkResult result;
  result.joints = seed.size() == finger.dof() ? seed : finger.rest;
  Eigen::Vector3d tip;
  Eigen::MatrixXd jacobian;
  for (int iteration = 0;; ++iteration) {
    jacobian = FingertipJacobian(finger, world_from_palm, result.joints, &tip);
    const Eigen::Vector3d error = target - tip;
    result.error = error.norm();
    result.iterations = iteration;
    if (result.error < options.tolerance || iteration >= options.max_iterations) break;
    // CLIK with the Jacobian transpose: dq = K J^T e (no inversion, hence cheap and robust).
    Eigen::VectorXd step = jacobian.transpose() * error;
    double alpha = 1.0;
    if (options.adaptive_step) {
      const Eigen::Vector3d jjte = jacobian * step;
      const double denom = jjte.squaredNorm();
      if (denom <= 1e-30) break;  // at a singularity orthogonal to the error
      alpha = error.dot(jjte) / denom;
    }
    step *= options.gain * alpha;
    const double largest = step.cwiseAbs().maxCoeff();
    if (largest > options.max_step) step *= options.max_step / largest;
    result.joints += step;
  }
  result.condition = ConditionNumber(jacobian);
  if (result.error >= options.tolerance) {
    result.status = IkStatus::kNotConverged;
  } else if (!finger.WithinLimits(result.joints)) {
    result.status = IkStatus::kJointLimits;
  } else {
    result.status = IkStatus::kConverged;
  }
  return result;
}

bool PalmSearchOptions::Check(std::string* why) const {
  auto fail = [&](const char* m) { if (why) *why = m; return false; };
  if (!(max_height >= min_height)) return fail("palm search: max_height must be >= min_height");
  if (!(height_step > 0.0)) return fail("palm search: height_step must be positive");
  return true;
}

Rigid3d PalmPoseAt(const Eigen::Vector3d& center, double yaw, double height) {
  return Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())),
                 center + Eigen::Vector3d(0, 0, height));
}

PalmSearchResult ChoosePalmPose(const HandModel& hand, const Eigen::Vector3d& center, double yaw,
                                const std::vector<Eigen::Vector3d>& contacts, const ClikOptions& ik,
                                const PalmSearchOptions& options, const PalmContactTest& accept) {
  Require(static_cast<int>(contacts.size()) == hand.finger_count(),
          "ChoosePalmPose: one contact per finger is required");
  PalmSearchResult best;
  best.worst_condition = std::numeric_limits<double>::infinity();
  const int steps = static_cast<int>(std::floor((options.max_height - options.min_height) / options.height_step + 1e-9));
  for (int s = 0; s <= steps; ++s) {
    const double height = options.min_height + s * options.height_step;
    const Rigid3d world_from_palm = PalmPoseAt(center, yaw, height);
    ++best.heights_tried;
    bool feasible = true;
    double worst = 0.0;
    std::vector<IkResult> solutions;
    for (int f = 0; f < hand.finger_count() && feasible; ++f) {
      const FingerModel& finger = hand.fingers[f];
      // Cheap pre-check: the contact must lie within the finger's reach of its first joint.
      const Eigen::Vector3d first_joint = world_from_palm * (finger.palm_from_base * finger.joints[0].origin);
      if ((contacts[f] - first_joint).norm() > finger.Reach()) { feasible = false; break; }
      IkResult r = SolveFingerIk(finger, world_from_palm, contacts[f], finger.rest, ik);
      if (!r.ok()) { feasible = false; break; }
      worst = std::max(worst, r.condition);
      solutions.push_back(std::move(r));
    }
    if (!feasible) continue;
    ++best.heights_feasible;
    bool accepted = static_cast<bool>(accept);
    for (int f = 0; f < hand.finger_count() && accepted; ++f) accepted = accept(f, world_from_palm, solutions[f]);
    best.heights_accepted += accepted;
    // An accepted height beats every merely reachable one; then the smaller worst condition.
    if ((accepted && !best.accepted) || (accepted == best.accepted && worst < best.worst_condition)) {
      best.found = true;
      best.accepted = accepted;
      best.worst_condition = worst;
      best.height = height;
      best.world_from_palm = world_from_palm;
      best.finger_solutions = std::move(solutions);
    }
  }
  if (best.found) {
    best.message = "palm at height " + std::to_string(best.height) + " m above the centre, worst finger condition " +
                   std::to_string(best.worst_condition);
    if (accept && !best.accepted) best.message += " (no height passes every contact criterion there)";
  } else {
    best.message = "no palm height in [" + std::to_string(options.min_height) + ", " +
                   std::to_string(options.max_height) + "] m lets every finger reach its initial contact";
  }
  return best;
}

}  // namespace fvg
