#include "fvg/calib/pose_errors.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "fvg/core/error.h"

namespace fvg {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

double AngleBetweenRotations(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const double c = 0.5 * ((a.transpose() * b).trace() - 1.0);
  return std::acos(std::clamp(c, -1.0, 1.0));
}

// Errors of cameras (rotation R_cam_from_world, centre C) after mapping the estimated world by
// x_true = s R x + t: centre -> s R C + t, cam_from_world rotation -> R_cam R^T.
PoseErrorStats Errors(const std::vector<Rigid3d>& estimated, const std::vector<Rigid3d>& truth,
                      const SharedOffset& offset) {
  PoseErrorStats stats;
  const std::size_t n = estimated.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Matrix3d r_est = estimated[i].RotationMatrix() * offset.rotation.transpose();
    const Eigen::Vector3d c_est =
        offset.scale * (offset.rotation * estimated[i].Inverse().translation) + offset.translation;
    const double angle = AngleBetweenRotations(r_est, truth[i].RotationMatrix()) * kRadToDeg;
    const double dist = (c_est - truth[i].Inverse().translation).norm();
    stats.per_view_rotation_deg.push_back(angle);
    stats.per_view_center_m.push_back(dist);
    stats.rotation_mean_deg += angle / n;
    stats.rotation_rms_deg += angle * angle / n;
    stats.rotation_max_deg = std::max(stats.rotation_max_deg, angle);
    stats.center_mean_m += dist / n;
    stats.center_rms_m += dist * dist / n;
    stats.center_max_m = std::max(stats.center_max_m, dist);
  }
  stats.rotation_rms_deg = std::sqrt(stats.rotation_rms_deg);
  stats.center_rms_m = std::sqrt(stats.center_rms_m);
  return stats;
}

Eigen::Matrix3Xd FramePoints(const std::vector<Rigid3d>& poses, double size) {
  Eigen::Matrix3Xd points(3, 4 * poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Rigid3d world_from_cam = poses[i].Inverse();
    points.col(4 * i) = world_from_cam.translation;
    for (int k = 0; k < 3; ++k) {
      points.col(4 * i + 1 + k) = world_from_cam * (size * Eigen::Vector3d::Unit(k));
    }
  }
  return points;
}

SharedOffset FromMatrix(const Eigen::Matrix4d& m, bool with_scale) {
  SharedOffset offset;
  const Eigen::Matrix3d sr = m.topLeftCorner<3, 3>();
  offset.scale = with_scale ? std::cbrt(sr.determinant()) : 1.0;
  offset.rotation = sr / offset.scale;
  offset.translation = m.topRightCorner<3, 1>();
  return offset;
}

}  // namespace

double SharedOffset::tilt_deg() const {
  return std::acos(std::clamp((rotation * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0)) * kRadToDeg;
}

double SharedOffset::yaw_deg() const {
  // Remove the tilt (the minimal rotation taking R z back to z); what is left turns about z.
  const Eigen::Vector3d z = rotation * Eigen::Vector3d::UnitZ();
  const Eigen::Matrix3d untilt =
      Eigen::Quaterniond::FromTwoVectors(z, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d yaw = untilt * rotation;
  return std::atan2(yaw(1, 0), yaw(0, 0)) * kRadToDeg;
}

PoseComparison ComparePoses(const std::vector<Rigid3d>& estimated, const std::vector<Rigid3d>& truth,
                            double frame_size_m) {
  Require(estimated.size() == truth.size() && !estimated.empty(),
          "pose comparison: estimated and true poses must be non-empty and of equal count");
  Require(frame_size_m > 0, "pose comparison: frame size must be > 0");
  PoseComparison out;
  out.absolute = Errors(estimated, truth, SharedOffset{});
  const Eigen::Matrix3Xd src = FramePoints(estimated, frame_size_m);
  const Eigen::Matrix3Xd dst = FramePoints(truth, frame_size_m);
  out.rigid_offset = FromMatrix(Eigen::umeyama(src, dst, false), false);
  out.similarity_offset = FromMatrix(Eigen::umeyama(src, dst, true), true);
  out.relative_rigid = Errors(estimated, truth, out.rigid_offset);
  out.relative_similarity = Errors(estimated, truth, out.similarity_offset);
  return out;
}

std::vector<Rigid3d> ApplySharedOffset(const std::vector<Rigid3d>& cam_from_world,
                                       const SharedOffset& offset) {
  std::vector<Rigid3d> out;
  out.reserve(cam_from_world.size());
  for (const Rigid3d& pose : cam_from_world) {
    const Eigen::Matrix3d r = pose.RotationMatrix() * offset.rotation.transpose();
    const Eigen::Vector3d c =
        offset.scale * (offset.rotation * pose.Inverse().translation) + offset.translation;
    out.emplace_back(Eigen::Quaterniond(r).normalized(), -(r * c));
  }
  return out;
}

}  // namespace fvg
