// The only file of fvg that includes Ceres (compile cost, and one place for the model).
#include "fvg/calib/bundle_adjustment.h"

#include <ceres/ceres.h>
#include <ceres/manifold.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <limits>
#include <memory>

#include "fvg/core/error.h"
#include "fvg/core/progress.h"

namespace fvg {
namespace {

constexpr double kPi = 3.14159265358979323846;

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

}  // namespace

RobustLoss ParseRobustLoss(const std::string& name) {
  if (name == "none") return RobustLoss::kNone;
  if (name == "huber") return RobustLoss::kHuber;
  if (name == "cauchy") return RobustLoss::kCauchy;
  throw Error("unknown robust loss '" + name + "' (expected none, huber or cauchy)");
}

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
  if (num_threads < 1) return fail("num_threads must be >= 1");
  return true;
}

Json BundleSummary::ToJson() const {
  return Json{{"solved", solved},
              {"termination", termination},
              {"message", message},
              {"brief_report", brief_report},
              {"iterations", iterations},
              {"initial_cost", initial_cost},
              {"final_cost", final_cost},
              {"time_ms", time_ms},
              {"num_residual_blocks", num_residual_blocks},
              {"num_parameters", num_parameters}};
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
        ceres_problem.AddResidualBlock(cost, make_loss(), he_rotation.data(), he_translation.data(), rotation,
                                       translation, points[obs.point].data());
      } else {
        auto* cost = new ceres::AutoDiffCostFunction<HandEyeReprojectionResidual, 2, 4, 3, 4, 3, 3>(
            new HandEyeReprojectionResidual(base));
        ceres_problem.AddResidualBlock(cost, make_loss(), he_rotation.data(), he_translation.data(), rotation,
                                       translation, points[obs.point].data());
      }
    } else if (on_table(obs.point)) {
      auto* cost = new ceres::AutoDiffCostFunction<TableReprojectionResidual, 2, 4, 3, 2>(
          new TableReprojectionResidual(base));
      ceres_problem.AddResidualBlock(cost, make_loss(), rotation, translation, points[obs.point].data());
    } else {
      auto* cost = new ceres::AutoDiffCostFunction<ReprojectionResidual, 2, 4, 3, 3>(
          new ReprojectionResidual(base));
      ceres_problem.AddResidualBlock(cost, make_loss(), rotation, translation, points[obs.point].data());
    }
    camera_used[obs.view] = true;
  }

  const double rotation_sigma_rad = options.prior_rotation_sigma_deg * kPi / 180.0;
  for (std::size_t i = 0; i < num_cameras; ++i) {
    if (!camera_used[i]) continue;  // unobserved: nothing to refine, left as it is
    double* rotation = rotations[i].data();
    double* translation = translations[i].data();
    const bool fixed = is_fixed(i);
    if (!fixed) {
      auto* prior = new ceres::AutoDiffCostFunction<PosePriorResidual, 6, 4, 3>(new PosePriorResidual(
          problem->prior_cam_from_world[i], rotation_sigma_rad, options.prior_center_sigma_m));
      ceres_problem.AddResidualBlock(prior, nullptr, rotation, translation);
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
          options.hand_eye_prior_rotation_deg * kPi / 180.0, options.hand_eye_prior_translation_m));
      ceres_problem.AddResidualBlock(prior, nullptr, he_rotation.data(), he_translation.data());
    }
  }

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_SCHUR;
  solver_options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.gradient_tolerance = options.gradient_tolerance;
  solver_options.parameter_tolerance = options.parameter_tolerance;
  solver_options.num_threads = options.num_threads;
  solver_options.minimizer_progress_to_stdout = false;
  solver_options.logging_type = ceres::SILENT;

  BundleSummary summary;
  summary.num_residual_blocks = ceres_problem.NumResidualBlocks();
  summary.num_parameters = ceres_problem.NumParameters();
  if (problem->observations.empty()) {
    summary.solved = true;
    summary.termination = "NO_OBSERVATIONS";
    summary.message = "nothing to solve";
    summary.time_ms = watch.ElapsedMs();
    return summary;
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
