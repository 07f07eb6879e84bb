#pragma once
// Rigid transform b_from_a: x_b = rotation * x_a + translation (COLMAP naming).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

namespace fvg {

struct Rigid3d {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Rigid3d() = default;
  Rigid3d(const Eigen::Quaterniond& r, const Eigen::Vector3d& t) : rotation(r), translation(t) {}
  // From a rotation matrix (must be a proper rotation; not checked here, see IsValid).
  Rigid3d(const Eigen::Matrix3d& r, const Eigen::Vector3d& t) : rotation(r), translation(t) {}

  Eigen::Vector3d operator*(const Eigen::Vector3d& x) const { return rotation * x + translation; }
  // (c_from_b * b_from_a) = c_from_a
  Rigid3d operator*(const Rigid3d& b_from_a) const {
    return {rotation * b_from_a.rotation, rotation * b_from_a.translation + translation};
  }
  Rigid3d Inverse() const {
    const Eigen::Quaterniond inv = rotation.conjugate();
    return {inv, -(inv * translation)};
  }
  Eigen::Matrix3d RotationMatrix() const { return rotation.toRotationMatrix(); }
  Eigen::Matrix<double, 3, 4> Matrix3x4() const;
  Eigen::Matrix4d Matrix4() const;

  // Finite, unit quaternion (within 1e-6), finite translation.
  bool IsValid(std::string* why = nullptr) const;
};

// Checks that `r` is a proper rotation (orthonormal within `tol`, det = +1).
bool IsRotationMatrix(const Eigen::Matrix3d& r, double tol = 1e-6, std::string* why = nullptr);

// Angle (radians) of the relative rotation between a and b.
double RotationAngle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

}  // namespace fvg
