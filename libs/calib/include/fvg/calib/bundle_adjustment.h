#pragma once
// Bundle adjustment of camera poses and scene points with Ceres (Ceres itself is confined to
// bundle_adjustment.cpp). The cost is
//   sum_obs  rho( |reprojection error|^2 / pixel_sigma^2 )            (Huber or Cauchy)
// + sum_views |2 vec(q_prior^-1 q)|^2 / rotation_sigma^2 + |C - C_prior|^2 / center_sigma^2
// with one prior per pose (rotation and camera centre C, the robot's quantities) keeping it
// near the given one. Points marked `on_table` have z = 0 exactly (2 parameters x, y): the
// known table plane fixes the tilt and height of the shared (gauge) transform. Yaw, x, y and
// scale of that transform are invisible in the images; only the priors hold them.
// Rotations live on ceres::EigenQuaternionManifold. Solved with Levenberg-Marquardt on the
// Schur complement (the points eliminated; sparse by default, a thread per core).
//
// Uncertainty (compute_uncertainty): at the solution, the reduced camera system S (points
// eliminated) of the robustified Jacobian plus the priors gives each pose's posterior
// covariance (the block of S^-1: includes the gauge, which only the priors hold) and its
// covariance given the other poses (the inverse of S's diagonal block: what the images
// determine about this pose relative to the rest). The latter, whitened by the prior, says how
// much of its prior variance the images leave (prior_share): near 1 in some direction, the
// images do not determine the pose there and only its prior holds it.
//
// Optional shared hand-eye correction (estimate_hand_eye): cam_from_world_i = H * P_i with one
// rigid H (camera frame, shared by every refined view: the robot's hand-eye error) and per-view
// poses P_i carrying the priors above. A camera-frame offset shared by all views is not a world
// transform: with poses that vary it is observable from the images (what hand-eye calibration
// exploits), so H takes the common part of the pose errors and the priors only hold the
// independent per-view rest. H has its own weak prior about the identity (optional).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "fvg/core/camera.h"
#include "fvg/core/json.h"

namespace fvg {

class Progress;

enum class RobustLoss { kNone, kHuber, kCauchy };
RobustLoss ParseRobustLoss(const std::string& name);  // "none", "huber", "cauchy"
std::string RobustLossName(RobustLoss loss);

enum class SchurSolver { kSparse, kDense };
SchurSolver ParseSchurSolver(const std::string& name);  // "sparse", "dense"
std::string SchurSolverName(SchurSolver solver);

struct BundleOptions {
  // Standard deviation of a keypoint position (px). 0.25: SIFT keypoints re-located by affine
  // patch alignment (RefineTrackKeypoints) reach 0.04-0.1 px RMS on rendered scenes, raw SIFT
  // ~0.2 px (docs/pose-refinement.md); it sets the weight of the images against the priors.
  double pixel_sigma = 0.25;
  RobustLoss loss = RobustLoss::kCauchy;
  // In units of pixel_sigma: 4 x 0.25 = 1 px. Wide enough that the first round, with poses still
  // pixels off, converges; outliers are removed by threshold between rounds.
  double loss_scale = 4.0;
  // Prior stiffness: standard deviation of each given pose about the truth.
  double prior_rotation_sigma_deg = 1.0;
  double prior_center_sigma_m = 0.01;
  bool refine_poses = true;             // false: structure only (poses held at the input)
  // Shared camera-frame correction H (see above); prior sigmas about the identity, <= 0: none.
  bool estimate_hand_eye = false;
  double hand_eye_prior_rotation_deg = 5.0;
  double hand_eye_prior_translation_m = 0.05;
  int max_iterations = 100;
  double function_tolerance = 1e-10;
  double gradient_tolerance = 1e-12;
  double parameter_tolerance = 1e-10;
  // SPARSE_SCHUR (SuiteSparse or Eigen's sparse Cholesky, whichever Ceres has) or DENSE_SCHUR;
  // the reduced camera system of 50 views is small, so both are fast: the time goes into the
  // Jacobians and the elimination of the points, which run on num_threads (0: all cores).
  SchurSolver schur_solver = SchurSolver::kSparse;
  int num_threads = 0;
  // Per-pose covariance and prior share at the solution (BundleProblem::uncertainty).
  bool compute_uncertainty = false;
  // Receives every solver iteration (a ceres::IterationCallback): count against max_iterations,
  // cost, trust region radius. nullptr = none. Not owned.
  Progress* progress = nullptr;

  bool Check(std::string* why = nullptr) const;
};

struct BundleObservation {
  int view = 0;
  int point = 0;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
};

// A pose's uncertainty at the solution, in the coordinates of its prior: the rotation vector
// of q_prior^-1 q (rad) and the camera centre (m).
struct PoseUncertainty {
  bool computed = false;                 // false: held constant, unobserved, or not requested
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();  // posterior
  double rotation_std_deg = 0.0;         // posterior: largest standard deviation over axes
  double center_std_m = 0.0;             // posterior: largest over centre directions
  // Given the other poses (relative to the rest of the views).
  Eigen::Matrix<double, 6, 6> conditional_covariance = Eigen::Matrix<double, 6, 6>::Zero();
  double conditional_rotation_std_deg = 0.0;
  double conditional_center_std_m = 0.0;
  // Eigenvalues of the conditional covariance whitened by the prior's (ascending, each in
  // (0, 1]): the fraction of the prior variance left in each direction. The largest is
  // prior_share.
  Eigen::Matrix<double, 6, 1> prior_fraction = Eigen::Matrix<double, 6, 1>::Zero();
  double prior_share = 1.0;
  Json ToJson() const;
};

struct BundleProblem {
  std::vector<Camera> cameras;                 // in: initial poses; out: refined
  std::vector<Rigid3d> prior_cam_from_world;   // one per camera (usually the given poses)
  std::vector<bool> camera_fixed;              // empty or one per camera: held constant
  std::vector<Eigen::Vector3d> points;         // in: initial; out: refined
  std::vector<bool> on_table;                  // empty or one per point: z = 0 constraint
  std::vector<BundleObservation> observations;
  // Shared hand-eye correction H (in: initial; out: estimated, with estimate_hand_eye):
  // cam_from_world_i = hand_eye * P_i where P_i is what the prior of view i constrains.
  // The cameras hold the composed poses both in and out.
  Rigid3d hand_eye;
  // Out, one per camera, with BundleOptions::compute_uncertainty.
  std::vector<PoseUncertainty> uncertainty;
};

struct BundleSummary {
  bool solved = false;          // Ceres ran and returned a usable solution
  std::string termination;      // CONVERGENCE, NO_CONVERGENCE, FAILURE, USER_SUCCESS, ...
  std::string message;          // Ceres' message
  std::string brief_report;     // ceres::Solver::Summary::BriefReport()
  int iterations = 0;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  double time_ms = 0.0;
  int num_residual_blocks = 0;
  int num_parameters = 0;
  std::string linear_solver;    // what Ceres used
  int num_threads = 0;
  double uncertainty_ms = 0.0;  // time of the covariance computation (when requested)
  Json ToJson() const;
};

// Solves in place. Throws fvg::Error on an inconsistent problem (indices out of range, NaN,
// a point behind a camera at the start).
BundleSummary BundleAdjust(const BundleOptions& options, BundleProblem* problem);

// Per-observation reprojection errors (pixels; approximates the distorted-image error by the
// focal length times the normalised-plane error), in problem.observations order. Points with
// on_table have their z treated as 0. Behind-camera observations get +infinity.
std::vector<double> ReprojectionErrors(const BundleProblem& problem);

}  // namespace fvg
