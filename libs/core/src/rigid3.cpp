#include "fvg/core/rigid3.h"

#include "fvg/core/limits.h"

#include <cmath>
#include <sstream>

namespace fvg {

Eigen::Matrix<double, 3, 4> Rigid3d::Matrix3x4() const {
  Eigen::Matrix<double, 3, 4> m;
  m.leftCols<3>() = RotationMatrix();
  m.col(3) = translation;
  return m;
}

Eigen::Matrix4d Rigid3d::Matrix4() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topRows<3>() = Matrix3x4();
  return m;
}

bool Rigid3d::IsValid(std::string* why) const {
  const auto fail = [&](const std::string& msg) {
    if (why) *why = msg;
    return false;
  };
  if (!rotation.coeffs().allFinite()) return fail("rotation is not finite (NaN or Inf)");
  if (!translation.allFinite()) return fail("translation is not finite (NaN or Inf)");
  if (translation.cwiseAbs().maxCoeff() > kMaxCoordinate)
    return fail("translation is beyond " + std::to_string(static_cast<long long>(kMaxCoordinate)) +
                " (the largest coordinate fvg accepts)");
  if (std::abs(rotation.norm() - 1.0) > 1e-6) {
    std::ostringstream s;
    s << "rotation quaternion is not unit (norm " << rotation.norm() << ")";
    return fail(s.str());
  }
  return true;
}

bool IsRotationMatrix(const Eigen::Matrix3d& r, double tol, std::string* why) {
  if (!r.allFinite()) {
    if (why) *why = "rotation matrix is not finite (NaN or Inf)";
    return false;
  }
  const double orth = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orth > tol) {
    if (why) *why = "matrix is not orthonormal (max |R^T R - I| = " + std::to_string(orth) + ")";
    return false;
  }
  if (r.determinant() < 0) {
    if (why) *why = "matrix is a reflection (det = -1), not a rotation";
    return false;
  }
  return true;
}

double RotationAngle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.angularDistance(b);
}

}  // namespace fvg
