// The only file of fvg that includes Ceres (compile cost, and one place for the model).
#include "fvg/calib/bundle_adjustment.h"

#include <ceres/ceres.h>
#include <ceres/manifold.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <array>
#include <numbers>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <memory>

#include "fvg/core/error.h"
#include "fvg/core/progress.h"
#include "parallel.h"

namespace fvg {
namespace {

// Each solver iteration to an fvg::Progress: "12/100 iterations, ...: cost 1.53e+03 (-2.1%)".
class IterationProgress : public ceres::IterationCallback {
 public:
  explicit IterationProgress(Progress* progress) : progress_(progress) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    if (progress_ != nullptr && progress_->Active()) {
      char detail[96];
      const double before = summary.cost + summary.cost_change;
      if (summary.iteration == 0 || !(before > 0))
        std::snprintf(detail, sizeof(detail), "cost %.4g", summary.cost);
      else
        std::snprintf(detail, sizeof(detail), "cost %.4g (%+.2g%%)%s", summary.cost, -100.0 * summary.cost_change / before,
                      summary.step_is_successful ? "" : ", step rejected");
      progress_->Step(static_cast<std::size_t>(summary.iteration), detail);
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  Progress* progress_;
};

// Reprojection of a free 3D point, residual in units of pixel_sigma on the (undistorted)
// normalised plane scaled by the focal lengths.
struct ReprojectionResidual {
  ReprojectionResidual(const Eigen::Vector2d& normalized, double fx, double fy, double sigma)
      : normalized_(normalized), fx_over_sigma_(fx / sigma), fy_over_sigma_(fy / sigma) {}

  template <typename T>
  bool operator()(const T* rotation_xyzw, const T* translation, const T* point, T* residual) const {
    const Eigen::Quaternion<T> rotation = Eigen::Map<const Eigen::Quaternion<T>>(rotation_xyzw);
    const Eigen::Matrix<T, 3, 1> t = Eigen::Map<const Eigen::Matrix<T, 3, 1>>(translation);
    const Eigen::Matrix<T, 3, 1> x = Eigen::Map<const Eigen::Matrix<T, 3, 1>>(point);
    return Project<T>(rotation, t, x, residual);
  }

  template <typename T>
  bool Project(const Eigen::Quaternion<T>& rotation, const Eigen::Matrix<T, 3, 1>& t,
               const Eigen::Matrix<T, 3, 1>& x, T* residual) const {
    const Eigen::Matrix<T, 3, 1> p = rotation * x + t;
    if (p.z() <= T(1e-9)) return false;  // behind the camera: step rejected by Ceres
    residual[0] = T(fx_over_sigma_) * (p.x() / p.z() - T(normalized_.x()));
    residual[1] = T(fy_over_sigma_) * (p.y() / p.z() - T(normalized_.y()));
    return true;
  }

  Eigen::Vector2d normalized_;
  double fx_over_sigma_;
  double fy_over_sigma_;
};

// The same for a point on the table plane: parameters (x, y), z = 0.
struct TableReprojectionResidual {
  explicit TableReprojectionResidual(const ReprojectionResidual& base) : base_(base) {}
  template <typename T>
  bool operator()(const T* rotation_xyzw, const T* translation, const T* point_xy, T* residual) const {
    const Eigen::Quaternion<T> rotation = Eigen::Map<const Eigen::Quaternion<T>>(rotation_xyzw);
    const Eigen::Matrix<T, 3, 1> t = Eigen::Map<const Eigen::Matrix<T, 3, 1>>(translation);
    const Eigen::Matrix<T, 3, 1> x(point_xy[0], point_xy[1], T(0));
    return base_.Project<T>(rotation, t, x, residual);
  }
  ReprojectionResidual base_;
};

// With the shared hand-eye correction H: x_cam = H * (P_i * x).
struct HandEyeReprojectionResidual {
  explicit HandEyeReprojectionResidual(const ReprojectionResidual& base) : base_(base) {}
  template <typename T>
  bool operator()(const T* he_rotation_xyzw, const T* he_translation, const T* rotation_xyzw,
                  const T* translation, const T* point, T* residual) const {
    const Eigen::Matrix<T, 3, 1> x = Eigen::Map<const Eigen::Matrix<T, 3, 1>>(point);
    return Compose<T>(he_rotation_xyzw, he_translation, rotation_xyzw, translation, x, residual);
  }
  template <typename T>
  bool Compose(const T* he_rotation_xyzw, const T* he_translation, const T* rotation_xyzw,
               const T* translation, const Eigen::Matrix<T, 3, 1>& x, T* residual) const {
    const Eigen::Quaternion<T> he_rotation = Eigen::Map<const Eigen::Quaternion<T>>(he_rotation_xyzw);
    const Eigen::Matrix<T, 3, 1> he_t = Eigen::Map<const Eigen::Matrix<T, 3, 1>>(he_translation);
    const Eigen::Quaternion<T> rotation = Eigen::Map<const Eigen::Quaternion<T>>(rotation_xyzw);
    const Eigen::Matrix<T, 3, 1> t = Eigen::Map<const Eigen::Matrix<T, 3, 1>>(translation);
    // (H * P) x = R_H (R_P x + t_P) + t_H = (R_H R_P) x + (R_H t_P + t_H)
    return base_.Project<T>(he_rotation * rotation, he_rotation * t + he_t, x, residual);
  }
  ReprojectionResidual base_;
};

struct HandEyeTableReprojectionResidual {
  explicit HandEyeTableReprojectionResidual(const ReprojectionResidual& base) : base_(base) {}
  template <typename T>
  bool operator()(const T* he_rotation_xyzw, const T* he_translation, const T* rotation_xyzw,
                  const T* translation, const T* point_xy, T* residual) const {
    const Eigen::Matrix<T, 3, 1> x(point_xy[0], point_xy[1], T(0));
    return base_.Compose<T>(he_rotation_xyzw, he_translation, rotation_xyzw, translation, x, residual);
  }
  HandEyeReprojectionResidual base_;
};

// Weak prior of the hand-eye correction about the identity: rotation vector and translation.
struct HandEyePriorResidual {
  HandEyePriorResidual(double rotation_sigma_rad, double translation_sigma_m)
      : inv_rotation_sigma_(1.0 / rotation_sigma_rad), inv_translation_sigma_(1.0 / translation_sigma_m) {}
  template <typename T>
  bool operator()(const T* rotation_xyzw, const T* translation, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> rotation(rotation_xyzw);
    Eigen::Matrix<T, 3, 1> v = T(2.0) * rotation.vec();
    if (rotation.w() < T(0)) v = -v;
    for (int k = 0; k < 3; ++k) {
      residual[k] = v[k] * T(inv_rotation_sigma_);
      residual[3 + k] = translation[k] * T(inv_translation_sigma_);
    }
    return true;
  }
  double inv_rotation_sigma_;
  double inv_translation_sigma_;
};

// Prior on one pose: rotation (small-angle vector of q_prior^-1 q) and camera centre.
struct PosePriorResidual {
  PosePriorResidual(const Rigid3d& prior, double rotation_sigma_rad, double center_sigma_m)
      : prior_rotation_inverse_(prior.rotation.conjugate()),
        prior_center_(prior.Inverse().translation),
        inv_rotation_sigma_(1.0 / rotation_sigma_rad),
        inv_center_sigma_(1.0 / center_sigma_m) {}

  template <typename T>
  bool operator()(const T* rotation_xyzw, const T* translation, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> rotation(rotation_xyzw);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t(translation);
    const Eigen::Quaternion<T> delta = prior_rotation_inverse_.cast<T>() * rotation;
    Eigen::Matrix<T, 3, 1> v = T(2.0) * delta.vec();
    if (delta.w() < T(0)) v = -v;
    const Eigen::Matrix<T, 3, 1> center = -(rotation.conjugate() * t);
    for (int k = 0; k < 3; ++k) {
      residual[k] = v[k] * T(inv_rotation_sigma_);
      residual[3 + k] = (center[k] - T(prior_center_[k])) * T(inv_center_sigma_);
    }
    return true;
  }

  Eigen::Quaterniond prior_rotation_inverse_;
  Eigen::Vector3d prior_center_;
  double inv_rotation_sigma_;
  double inv_center_sigma_;
};

std::string TerminationName(ceres::TerminationType type) {
  return ceres::TerminationTypeToString(type);
}

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

void ValidateProblem(const BundleProblem& problem) {
  const std::size_t num_cameras = problem.cameras.size();
  Require(num_cameras > 0, "bundle adjustment: no cameras");
  Require(problem.prior_cam_from_world.size() == num_cameras,
          "bundle adjustment: one prior pose per camera is required");
  Require(problem.camera_fixed.empty() || problem.camera_fixed.size() == num_cameras,
          "bundle adjustment: camera_fixed must be empty or one per camera");
  Require(problem.on_table.empty() || problem.on_table.size() == problem.points.size(),
          "bundle adjustment: on_table must be empty or one per point");
  for (std::size_t i = 0; i < num_cameras; ++i) {
    std::string why;
    Require(problem.cameras[i].IsValid(&why),
            "bundle adjustment: camera " + std::to_string(i) + ": ", why);
    Require(problem.prior_cam_from_world[i].IsValid(&why),
            "bundle adjustment: prior pose " + std::to_string(i) + ": ", why);
  }
  for (std::size_t j = 0; j < problem.points.size(); ++j) {
    Require(Finite(problem.points[j]), "bundle adjustment: point " + std::to_string(j) + " is not finite");
  }
  for (const BundleObservation& obs : problem.observations) {
    Require(obs.view >= 0 && obs.view < static_cast<int>(num_cameras) && obs.point >= 0 &&
                obs.point < static_cast<int>(problem.points.size()),
            "bundle adjustment: observation index out of range");
    Require(obs.pixel.allFinite(), "bundle adjustment: observation pixel is not finite");
  }
}

Eigen::Matrix3d SkewMatrix(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// Camera-part columns of one parameter "group" (a pose: rotation tangent 3 + translation 3).
constexpr int kPoseDim = 6;

// Reduced camera system of a Jacobian whose columns are [pose groups (6 each) | points] and
// whose rows each touch at most one point: S = U - W V^-1 W^T, accumulated point by point.
// `point_column` / `point_dim` give each point's first column and size (2 or 3).
Eigen::MatrixXd ReducedCameraSystem(const ceres::CRSMatrix& jacobian, int pose_columns,
                                    const std::vector<int>& column_point, const std::vector<int>& point_column,
                                    const std::vector<int>& point_dim) {
  Eigen::MatrixXd reduced = Eigen::MatrixXd::Zero(pose_columns, pose_columns);
  const int num_points = static_cast<int>(point_column.size());
  // Rows of each point (rows without a point only add to U).
  std::vector<std::vector<int>> rows_of_point(num_points);
  for (int r = 0; r < jacobian.num_rows; ++r) {
    int point = -1;
    for (int k = jacobian.rows[r]; k < jacobian.rows[r + 1]; ++k) {
      if (jacobian.cols[k] >= pose_columns) {
        point = column_point[jacobian.cols[k] - pose_columns];
        break;
      }
    }
    if (point >= 0) {
      rows_of_point[point].push_back(r);
    } else {
      for (int a = jacobian.rows[r]; a < jacobian.rows[r + 1]; ++a)
        for (int b = jacobian.rows[r]; b < jacobian.rows[r + 1]; ++b)
          reduced(jacobian.cols[a], jacobian.cols[b]) += jacobian.values[a] * jacobian.values[b];
    }
  }
  for (int j = 0; j < num_points; ++j) {
    const std::vector<int>& rows = rows_of_point[j];
    if (rows.empty()) continue;
    // The pose groups this point's rows touch, and the local dense blocks A (poses), B (point).
    std::map<int, int> group_slot;
    for (const int r : rows) {
      for (int k = jacobian.rows[r]; k < jacobian.rows[r + 1]; ++k) {
        if (jacobian.cols[k] < pose_columns) group_slot.emplace(jacobian.cols[k] / kPoseDim, 0);
      }
    }
    int slot = 0;
    for (auto& [group, index] : group_slot) index = slot++;
    const int dim = point_dim[j];
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(static_cast<int>(rows.size()), kPoseDim * slot);
    Eigen::MatrixXd B = Eigen::MatrixXd::Zero(static_cast<int>(rows.size()), dim);
    for (int i = 0; i < static_cast<int>(rows.size()); ++i) {
      const int r = rows[i];
      for (int k = jacobian.rows[r]; k < jacobian.rows[r + 1]; ++k) {
        const int c = jacobian.cols[k];
        if (c < pose_columns) {
          A(i, kPoseDim * group_slot[c / kPoseDim] + c % kPoseDim) = jacobian.values[k];
        } else {
          B(i, c - pose_columns - point_column[j]) = jacobian.values[k];
        }
      }
    }
    const Eigen::MatrixXd V = B.transpose() * B;
    // Pseudo-inverse of V: a point seen along (nearly) one ray constrains no pose through its depth.
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(V);
    const double largest = eig.eigenvalues().maxCoeff();
    Eigen::VectorXd inverse_values = Eigen::VectorXd::Zero(dim);
    for (int k = 0; k < dim; ++k) {
      if (eig.eigenvalues()(k) > 1e-12 * largest) inverse_values(k) = 1.0 / eig.eigenvalues()(k);
    }
    const Eigen::MatrixXd V_inverse = eig.eigenvectors() * inverse_values.asDiagonal() * eig.eigenvectors().transpose();
    const Eigen::MatrixXd W = A.transpose() * B;
    const Eigen::MatrixXd local = A.transpose() * A - W * V_inverse * W.transpose();
    for (const auto& [ga, sa] : group_slot) {
      for (const auto& [gb, sb] : group_slot) {
        reduced.block<kPoseDim, kPoseDim>(kPoseDim * ga, kPoseDim * gb) +=
            local.block<kPoseDim, kPoseDim>(kPoseDim * sa, kPoseDim * sb);
      }
    }
  }
  return reduced;
}

}  // namespace

RobustLoss ParseRobustLoss(const std::string& name) {
  if (name == "none") return RobustLoss::kNone;
  if (name == "huber") return RobustLoss::kHuber;
  if (name == "cauchy") return RobustLoss::kCauchy;
  throw Error("unknown robust loss '" + name + "' (expected none, huber or cauchy)");
}

SchurSolver ParseSchurSolver(const std::string& name) {
  if (name == "sparse") return SchurSolver::kSparse;
  if (name == "dense") return SchurSolver::kDense;
  throw Error("unknown Schur solver '" + name + "' (expected sparse or dense)");
}

std::string SchurSolverName(SchurSolver solver) { return solver == SchurSolver::kSparse ? "sparse" : "dense"; }

std::string RobustLossName(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::kNone: return "none";
    case RobustLoss::kHuber: return "huber";
    case RobustLoss::kCauchy: return "cauchy";
  }
  return "?";
}

bool BundleOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& message) {
    if (why) *why = message;
    return false;
  };
  if (!(pixel_sigma > 0)) return fail("pixel_sigma must be > 0");
  if (!(loss_scale > 0)) return fail("loss_scale must be > 0");
  if (!(prior_rotation_sigma_deg > 0)) return fail("prior_rotation_sigma_deg must be > 0");
  if (!(prior_center_sigma_m > 0)) return fail("prior_center_sigma_m must be > 0");
  if (!std::isfinite(hand_eye_prior_rotation_deg) || !std::isfinite(hand_eye_prior_translation_m))
    return fail("hand-eye prior sigmas must be finite (<= 0: no prior)");
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  if (num_threads < 0 || num_threads > 4096) return fail("num_threads must be in 0..4096 (0: all cores)");
  return true;
}

std::vector<double> ReprojectionErrors(const BundleProblem& problem) {
  std::vector<double> errors;
  errors.reserve(problem.observations.size());
  for (const BundleObservation& obs : problem.observations) {
    const Camera& camera = problem.cameras.at(obs.view);
    Eigen::Vector3d x = problem.points.at(obs.point);
    if (!problem.on_table.empty() && problem.on_table[obs.point]) x.z() = 0.0;
    const Eigen::Vector3d p = camera.cam_from_world * x;
    if (!(p.z() > 1e-9)) {
      errors.push_back(std::numeric_limits<double>::infinity());
      continue;
    }
    const Eigen::Vector2d normalized = camera.intrinsics.NormalizedFromImage(obs.pixel);
    const double dx = camera.intrinsics.fx * (p.x() / p.z() - normalized.x());
    const double dy = camera.intrinsics.fy * (p.y() / p.z() - normalized.y());
    errors.push_back(std::hypot(dx, dy));
  }
  return errors;
}

BundleSummary BundleAdjust(const BundleOptions& options, BundleProblem* problem) {
  std::string why;
  Require(options.Check(&why), "bundle adjustment options: ", why);
  Require(problem != nullptr, "bundle adjustment: no problem");
  ValidateProblem(*problem);
  for (const double e : ReprojectionErrors(*problem)) {
    Require(std::isfinite(e), "bundle adjustment: a point lies behind a camera that observes it");
  }

  const Stopwatch watch;
  const std::size_t num_cameras = problem->cameras.size();
  const std::size_t num_points = problem->points.size();
  auto on_table = [&](std::size_t j) { return !problem->on_table.empty() && problem->on_table[j]; };

  // Which cameras are held at their input, and whether the shared hand-eye correction H is
  // estimated (only for refined cameras: a held camera must not move with H).
  auto is_fixed = [&](std::size_t i) {
    return !options.refine_poses || (!problem->camera_fixed.empty() && problem->camera_fixed[i]);
  };
  const bool with_hand_eye = options.estimate_hand_eye && options.refine_poses;
  Require(problem->hand_eye.IsValid(&why), "bundle adjustment: hand-eye: ", why);
  const Rigid3d hand_eye_initial = with_hand_eye ? problem->hand_eye : Rigid3d();
  const Rigid3d hand_eye_inverse = hand_eye_initial.Inverse();
  std::array<double, 4> he_rotation;
  std::array<double, 3> he_translation;
  {
    const Eigen::Quaterniond q = hand_eye_initial.rotation.normalized();
    he_rotation = {q.x(), q.y(), q.z(), q.w()};
    const Eigen::Vector3d& t = hand_eye_initial.translation;
    he_translation = {t.x(), t.y(), t.z()};
  }

  // Parameter storage: Eigen quaternion order (x, y, z, w) for EigenQuaternionManifold.
  // With H, refined cameras store P_i = H^-1 * cam_from_world_i.
  std::vector<std::array<double, 4>> rotations(num_cameras);
  std::vector<std::array<double, 3>> translations(num_cameras);
  for (std::size_t i = 0; i < num_cameras; ++i) {
    const Rigid3d pose = (with_hand_eye && !is_fixed(i))
                             ? hand_eye_inverse * problem->cameras[i].cam_from_world
                             : problem->cameras[i].cam_from_world;
    const Eigen::Quaterniond q = pose.rotation.normalized();
    rotations[i] = {q.x(), q.y(), q.z(), q.w()};
    const Eigen::Vector3d& t = pose.translation;
    translations[i] = {t.x(), t.y(), t.z()};
  }
  std::vector<std::array<double, 3>> points(num_points);
  for (std::size_t j = 0; j < num_points; ++j) {
    const Eigen::Vector3d& x = problem->points[j];
    points[j] = {x.x(), x.y(), on_table(j) ? 0.0 : x.z()};
  }

  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem ceres_problem(problem_options);

  // One loss object per residual block (Ceres takes ownership of each; cheap).
  auto make_loss = [&]() -> ceres::LossFunction* {
    switch (options.loss) {
      case RobustLoss::kNone: return nullptr;
      case RobustLoss::kHuber: return new ceres::HuberLoss(options.loss_scale);
      case RobustLoss::kCauchy: return new ceres::CauchyLoss(options.loss_scale);
    }
    return nullptr;
  };

  std::vector<bool> camera_used(num_cameras, false);
  std::vector<bool> point_used(num_points, false);
  std::vector<ceres::ResidualBlockId> reprojection_blocks, prior_blocks;
  reprojection_blocks.reserve(problem->observations.size());
  for (const BundleObservation& obs : problem->observations) {
    const Camera& camera = problem->cameras[obs.view];
    const ReprojectionResidual base(camera.intrinsics.NormalizedFromImage(obs.pixel),
                                    camera.intrinsics.fx, camera.intrinsics.fy, options.pixel_sigma);
    double* rotation = rotations[obs.view].data();
    double* translation = translations[obs.view].data();
    if (with_hand_eye && !is_fixed(obs.view)) {
      if (on_table(obs.point)) {
        auto* cost = new ceres::AutoDiffCostFunction<HandEyeTableReprojectionResidual, 2, 4, 3, 4, 3, 2>(
            new HandEyeTableReprojectionResidual(base));
        reprojection_blocks.push_back(ceres_problem.AddResidualBlock(
            cost, make_loss(), he_rotation.data(), he_translation.data(), rotation, translation,
            points[obs.point].data()));
      } else {
        auto* cost = new ceres::AutoDiffCostFunction<HandEyeReprojectionResidual, 2, 4, 3, 4, 3, 3>(
            new HandEyeReprojectionResidual(base));
        reprojection_blocks.push_back(ceres_problem.AddResidualBlock(
            cost, make_loss(), he_rotation.data(), he_translation.data(), rotation, translation,
            points[obs.point].data()));
      }
    } else if (on_table(obs.point)) {
      auto* cost = new ceres::AutoDiffCostFunction<TableReprojectionResidual, 2, 4, 3, 2>(
          new TableReprojectionResidual(base));
      reprojection_blocks.push_back(
          ceres_problem.AddResidualBlock(cost, make_loss(), rotation, translation, points[obs.point].data()));
    } else {
      auto* cost = new ceres::AutoDiffCostFunction<ReprojectionResidual, 2, 4, 3, 3>(
          new ReprojectionResidual(base));
      reprojection_blocks.push_back(
          ceres_problem.AddResidualBlock(cost, make_loss(), rotation, translation, points[obs.point].data()));
    }
    camera_used[obs.view] = true;
    point_used[obs.point] = true;
  }

  const double rotation_sigma_rad = options.prior_rotation_sigma_deg * std::numbers::pi / 180.0;
  for (std::size_t i = 0; i < num_cameras; ++i) {
    if (!camera_used[i]) continue;  // unobserved: nothing to refine, left as it is
    double* rotation = rotations[i].data();
    double* translation = translations[i].data();
    const bool fixed = is_fixed(i);
    if (!fixed) {
      auto* prior = new ceres::AutoDiffCostFunction<PosePriorResidual, 6, 4, 3>(new PosePriorResidual(
          problem->prior_cam_from_world[i], rotation_sigma_rad, options.prior_center_sigma_m));
      prior_blocks.push_back(ceres_problem.AddResidualBlock(prior, nullptr, rotation, translation));
    }
    ceres_problem.SetManifold(rotation, new ceres::EigenQuaternionManifold());
    if (fixed) {
      ceres_problem.SetParameterBlockConstant(rotation);
      ceres_problem.SetParameterBlockConstant(translation);
    }
  }

  bool hand_eye_used = false;
  if (with_hand_eye) {
    for (std::size_t i = 0; i < num_cameras; ++i) hand_eye_used = hand_eye_used || (camera_used[i] && !is_fixed(i));
  }
  if (hand_eye_used) {
    ceres_problem.SetManifold(he_rotation.data(), new ceres::EigenQuaternionManifold());
    if (options.hand_eye_prior_rotation_deg > 0 && options.hand_eye_prior_translation_m > 0) {
      auto* prior = new ceres::AutoDiffCostFunction<HandEyePriorResidual, 6, 4, 3>(new HandEyePriorResidual(
          options.hand_eye_prior_rotation_deg * std::numbers::pi / 180.0, options.hand_eye_prior_translation_m));
      prior_blocks.push_back(ceres_problem.AddResidualBlock(prior, nullptr, he_rotation.data(), he_translation.data()));
    }
  }

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_SCHUR;
  if (options.schur_solver == SchurSolver::kSparse) {
    for (const auto library : {ceres::SUITE_SPARSE, ceres::EIGEN_SPARSE, ceres::CX_SPARSE}) {
      if (ceres::IsSparseLinearAlgebraLibraryTypeAvailable(library)) {
        solver_options.linear_solver_type = ceres::SPARSE_SCHUR;
        solver_options.sparse_linear_algebra_library_type = library;
        break;
      }
    }
  }
  solver_options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.gradient_tolerance = options.gradient_tolerance;
  solver_options.parameter_tolerance = options.parameter_tolerance;
  solver_options.num_threads = calib_internal::ThreadCount(options.num_threads);
  solver_options.minimizer_progress_to_stdout = false;
  solver_options.logging_type = ceres::SILENT;

  BundleSummary summary;
  summary.num_residual_blocks = ceres_problem.NumResidualBlocks();
  summary.num_parameters = ceres_problem.NumParameters();
  summary.num_threads = solver_options.num_threads;
  summary.linear_solver = ceres::LinearSolverTypeToString(solver_options.linear_solver_type);
  if (problem->observations.empty()) {
    summary.solved = true;
    summary.termination = "NO_OBSERVATIONS";
    summary.message = "nothing to solve";
    summary.time_ms = watch.ElapsedMs();
    return summary;
  }

  IterationProgress iteration_progress(options.progress);
  if (options.progress != nullptr) {
    options.progress->SetTotal(static_cast<std::size_t>(options.max_iterations));
    options.progress->SetTotalIsBound(true);  // the solver usually converges before the limit
    solver_options.callbacks.push_back(&iteration_progress);
  }
  ceres::Solver::Summary ceres_summary;
  ceres::Solve(solver_options, &ceres_problem, &ceres_summary);

  summary.termination = TerminationName(ceres_summary.termination_type);
  summary.message = ceres_summary.message;
  summary.brief_report = ceres_summary.BriefReport();
  summary.iterations = static_cast<int>(ceres_summary.iterations.size());
  summary.initial_cost = ceres_summary.initial_cost;
  summary.final_cost = ceres_summary.final_cost;
  summary.solved = ceres_summary.IsSolutionUsable();
  summary.time_ms = watch.ElapsedMs();
  if (!summary.solved) return summary;  // inputs untouched

  problem->uncertainty.assign(num_cameras, PoseUncertainty{});
  if (options.compute_uncertainty && options.refine_poses) {
    const Stopwatch uncertainty_watch;
    // Columns: pose groups (rotation tangent 3 + translation 3) of the refined cameras, the
    // hand-eye block when estimated, then the points.
    ceres::Problem::EvaluateOptions evaluate;
    evaluate.num_threads = solver_options.num_threads;
    std::vector<int> group_camera;  // camera of each pose group (-1: hand-eye)
    for (std::size_t i = 0; i < num_cameras; ++i) {
      if (!camera_used[i] || is_fixed(i)) continue;
      evaluate.parameter_blocks.push_back(rotations[i].data());
      evaluate.parameter_blocks.push_back(translations[i].data());
      group_camera.push_back(static_cast<int>(i));
    }
    if (hand_eye_used) {
      evaluate.parameter_blocks.push_back(he_rotation.data());
      evaluate.parameter_blocks.push_back(he_translation.data());
      group_camera.push_back(-1);
    }
    const int pose_columns = kPoseDim * static_cast<int>(group_camera.size());
    std::vector<int> column_point, point_column, point_dim;
    for (std::size_t j = 0; j < num_points; ++j) {
      if (!point_used[j]) continue;
      const int dim = on_table(j) ? 2 : 3;
      point_column.push_back(static_cast<int>(column_point.size()));
      point_dim.push_back(dim);
      for (int k = 0; k < dim; ++k) column_point.push_back(static_cast<int>(point_dim.size()) - 1);
      evaluate.parameter_blocks.push_back(points[j].data());
    }
    if (pose_columns > 0) {
      evaluate.residual_blocks = reprojection_blocks;
      ceres::CRSMatrix data_jacobian, prior_jacobian;
      double cost = 0.0;
      const bool data_ok = ceres_problem.Evaluate(evaluate, &cost, nullptr, nullptr, &data_jacobian);
      evaluate.residual_blocks = prior_blocks;
      const bool prior_ok =
          prior_blocks.empty() || ceres_problem.Evaluate(evaluate, &cost, nullptr, nullptr, &prior_jacobian);
      if (data_ok && prior_ok) {
        Eigen::MatrixXd information =
            ReducedCameraSystem(data_jacobian, pose_columns, column_point, point_column, point_dim);
        if (!prior_blocks.empty()) {
          information += ReducedCameraSystem(prior_jacobian, pose_columns, column_point, point_column, point_dim);
        }
        const Eigen::LDLT<Eigen::MatrixXd> ldlt(information);
        if (ldlt.info() == Eigen::Success && ldlt.isPositive()) {
          const Eigen::MatrixXd covariance = ldlt.solve(Eigen::MatrixXd::Identity(pose_columns, pose_columns));
          Eigen::Matrix<double, 6, 1> prior_sigma;
          prior_sigma << Eigen::Vector3d::Constant(rotation_sigma_rad), Eigen::Vector3d::Constant(options.prior_center_sigma_m);
          for (std::size_t g = 0; g < group_camera.size(); ++g) {
            const int i = group_camera[g];
            if (i < 0) continue;
            // Tangent (delta, t) -> prior coordinates (v = 2 R^T delta, dC = -2 R^T [t]x delta - R^T dt).
            const Eigen::Matrix3d R =
                Eigen::Quaterniond(rotations[i][3], rotations[i][0], rotations[i][1], rotations[i][2]).normalized().toRotationMatrix();
            const Eigen::Vector3d t(translations[i][0], translations[i][1], translations[i][2]);
            Eigen::Matrix<double, 6, 6> M = Eigen::Matrix<double, 6, 6>::Zero();
            M.topLeftCorner<3, 3>() = 2.0 * R.transpose();
            M.bottomLeftCorner<3, 3>() = -2.0 * R.transpose() * SkewMatrix(t);
            M.bottomRightCorner<3, 3>() = -R.transpose();
            PoseUncertainty& u = problem->uncertainty[i];
            const auto block = information.block<kPoseDim, kPoseDim>(kPoseDim * g, kPoseDim * g);
            u.covariance = M * covariance.block<kPoseDim, kPoseDim>(kPoseDim * g, kPoseDim * g) * M.transpose();
            u.conditional_covariance =
                M * Eigen::Matrix<double, 6, 6>(block).inverse() * M.transpose();
            auto largest_std = [](const Eigen::Matrix3d& c) {
              return std::sqrt(std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(c).eigenvalues().maxCoeff()));
            };
            u.rotation_std_deg = largest_std(u.covariance.topLeftCorner<3, 3>()) * 180.0 / std::numbers::pi;
            u.center_std_m = largest_std(u.covariance.bottomRightCorner<3, 3>());
            u.conditional_rotation_std_deg = largest_std(u.conditional_covariance.topLeftCorner<3, 3>()) * 180.0 / std::numbers::pi;
            u.conditional_center_std_m = largest_std(u.conditional_covariance.bottomRightCorner<3, 3>());
            const Eigen::Matrix<double, 6, 6> whitened = prior_sigma.cwiseInverse().asDiagonal() *
                                                         u.conditional_covariance *
                                                         prior_sigma.cwiseInverse().asDiagonal();
            const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(whitened);
            u.prior_fraction = eig.eigenvalues();
            u.prior_share = eig.eigenvalues().maxCoeff();
            u.computed = true;
          }
        }
      }
    }
    summary.uncertainty_ms = uncertainty_watch.ElapsedMs();
  }

  const Rigid3d hand_eye_final =
      hand_eye_used ? Rigid3d(Eigen::Quaterniond(he_rotation[3], he_rotation[0], he_rotation[1], he_rotation[2]).normalized(),
                              Eigen::Vector3d(he_translation[0], he_translation[1], he_translation[2]))
                    : hand_eye_initial;
  for (std::size_t i = 0; i < num_cameras; ++i) {
    if (!camera_used[i] || is_fixed(i)) continue;  // parameters untouched: keep the exact input
    const auto& r = rotations[i];
    const auto& t = translations[i];
    const Rigid3d pose(Eigen::Quaterniond(r[3], r[0], r[1], r[2]).normalized(), Eigen::Vector3d(t[0], t[1], t[2]));
    problem->cameras[i].cam_from_world = with_hand_eye ? hand_eye_final * pose : pose;
  }
  if (with_hand_eye) problem->hand_eye = hand_eye_final;
  for (std::size_t j = 0; j < num_points; ++j) {
    problem->points[j] = Eigen::Vector3d(points[j][0], points[j][1], on_table(j) ? 0.0 : points[j][2]);
  }
  return summary;
}

}  // namespace fvg
