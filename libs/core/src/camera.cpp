#include "fvg/core/camera.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "fvg/core/error.h"
#include "fvg/core/limits.h"

namespace fvg {

Eigen::Matrix3d CameraIntrinsics::K() const {
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

bool CameraIntrinsics::HasDistortion() const {
  for (double d : distortion)
    if (d != 0.0) return true;
  return false;
}

bool CameraIntrinsics::IsValid(std::string* why) const {
  const auto fail = [&](const std::string& msg) {
    if (why) *why = msg;
    return false;
  };
  if (width <= 0 || height <= 0) return fail("image size must be positive");
  if (!std::isfinite(fx) || !std::isfinite(fy) || !std::isfinite(cx) || !std::isfinite(cy))
    return fail("intrinsics are not finite (NaN or Inf)");
  if (fx <= 0 || fy <= 0) return fail("focal lengths must be positive (fx, fy)");
  if (width > kMaxImageSide || height > kMaxImageSide)
    return fail("image size " + std::to_string(width) + "x" + std::to_string(height) + " is beyond " +
                std::to_string(kMaxImageSide) + " pixels a side");
  const double pixels = static_cast<double>(width) * height;
  if (!limits::kImagePixels.Allows(pixels)) return fail("image size: " + limits::kImagePixels.Message(pixels));
  // A pinhole camera between ~179 and ~0.006 degrees of field of view: beyond it the model means
  // nothing, and the reconstruction's pixel-sized steps along a ray would never end.
  const double side = std::max(width, height);
  if (std::max(fx, fy) > kMaxFocalPerSide * side || std::min(fx, fy) < kMinFocalPerSide * side) {
    std::ostringstream s;
    s << "focal lengths (fx " << fx << ", fy " << fy << ") must lie within [" << kMinFocalPerSide << ", "
      << kMaxFocalPerSide << "] x the image's larger side (" << side << " px)";
    return fail(s.str());
  }
  if (std::abs(cx) > kMaxFocalPerSide * side || std::abs(cy) > kMaxFocalPerSide * side)
    return fail("principal point (cx, cy) is absurdly far outside the image");
  const std::size_t n = distortion.size();
  if (n != 0 && n != 4 && n != 5 && n != 8)
    return fail("distortion must have 0, 4, 5 or 8 coefficients (OpenCV k1 k2 p1 p2 [k3 [k4 k5 k6]])");
  for (double d : distortion) {
    if (!std::isfinite(d)) return fail("distortion coefficient is not finite");
    if (std::abs(d) > kMaxDistortionCoefficient)
      return fail("distortion coefficient " + std::to_string(d) + " is beyond +-" +
                  std::to_string(static_cast<int>(kMaxDistortionCoefficient)));
  }
  return true;
}

namespace {
// OpenCV's model applied to a normalised point.
Eigen::Vector2d Distort(const std::vector<double>& d, const Eigen::Vector2d& p) {
  if (d.empty()) return p;
  const double k1 = d[0], k2 = d[1], p1 = d[2], p2 = d[3];
  const double k3 = d.size() > 4 ? d[4] : 0.0;
  const double k4 = d.size() > 5 ? d[5] : 0.0, k5 = d.size() > 6 ? d[6] : 0.0,
               k6 = d.size() > 7 ? d[7] : 0.0;
  const double x = p.x(), y = p.y();
  const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
  const double radial = (1 + k1 * r2 + k2 * r4 + k3 * r6) / (1 + k4 * r2 + k5 * r4 + k6 * r6);
  return {x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
          y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y};
}
}  // namespace

Eigen::Vector2d CameraIntrinsics::ImageFromNormalized(const Eigen::Vector2d& normalized) const {
  const Eigen::Vector2d d = HasDistortion() ? Distort(distortion, normalized) : normalized;
  return {fx * d.x() + cx, fy * d.y() + cy};
}

Eigen::Vector2d CameraIntrinsics::Project(const Eigen::Vector3d& point_cam) const {
  return ImageFromNormalized(point_cam.hnormalized());
}

Eigen::Vector2d CameraIntrinsics::NormalizedFromImage(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d distorted((pixel.x() - cx) / fx, (pixel.y() - cy) / fy);
  if (!HasDistortion()) return distorted;
  // Newton iterations on the forward model with a numeric Jacobian: converges in a few steps
  // for the moderate distortions of real lenses, and is exact to ~1e-12 on the normalised plane.
  Eigen::Vector2d u = distorted;
  for (int it = 0; it < 20; ++it) {
    const Eigen::Vector2d r = Distort(distortion, u) - distorted;
    if (r.squaredNorm() < 1e-24) break;
    const double h = 1e-7;
    Eigen::Matrix2d j;
    j.col(0) = (Distort(distortion, u + Eigen::Vector2d(h, 0)) - Distort(distortion, u)) / h;
    j.col(1) = (Distort(distortion, u + Eigen::Vector2d(0, h)) - Distort(distortion, u)) / h;
    u -= j.lu().solve(r);
  }
  return u;
}

bool CameraIntrinsics::InImage(const Eigen::Vector2d& pixel) const {
  return pixel.x() >= -0.5 && pixel.y() >= -0.5 && pixel.x() < width - 0.5 && pixel.y() < height - 0.5;
}

CameraIntrinsics CameraIntrinsics::Scaled(double factor) const {
  CameraIntrinsics s = *this;
  s.width = static_cast<int>(std::lround(width * factor));
  s.height = static_cast<int>(std::lround(height * factor));
  s.fx = fx * factor;
  s.fy = fy * factor;
  // Pixel centres: x_new + 0.5 = factor * (x_old + 0.5).
  s.cx = (cx + 0.5) * factor - 0.5;
  s.cy = (cy + 0.5) * factor - 0.5;
  return s;
}

Eigen::Vector3d Camera::Center() const {
  return -(cam_from_world.rotation.conjugate() * cam_from_world.translation);
}

Eigen::Vector3d Camera::OpticalAxis() const {
  return cam_from_world.rotation.conjugate() * Eigen::Vector3d::UnitZ();
}

double Camera::Depth(const Eigen::Vector3d& point_world) const {
  return (cam_from_world * point_world).z();
}

std::optional<Eigen::Vector2d> Camera::ProjectWorld(const Eigen::Vector3d& point_world) const {
  const Eigen::Vector3d p = cam_from_world * point_world;
  if (!(p.z() > 0)) return std::nullopt;
  return intrinsics.Project(p);
}

Ray Camera::ViewingRay(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector3d dir_cam = intrinsics.NormalizedFromImage(pixel).homogeneous().normalized();
  return {Center(), cam_from_world.rotation.conjugate() * dir_cam};
}

Eigen::Matrix<double, 3, 4> Camera::ProjectionMatrix() const {
  return intrinsics.K() * cam_from_world.Matrix3x4();
}

bool Camera::IsValid(std::string* why) const {
  return intrinsics.IsValid(why) && cam_from_world.IsValid(why);
}

Rigid3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up_world) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Require(z.allFinite(), "LookAt: eye and target coincide");
  // Image "down" (+y) is opposite to the world up projected on the image plane; when looking
  // along the up direction, fall back to world +y as "up" so the top view is well defined.
  Eigen::Vector3d up = up_world;
  if (std::abs(z.dot(up.normalized())) > 1 - 1e-9) up = Eigen::Vector3d::UnitY();
  // y (image down) = -(up projected on the image plane); x = y × z makes (x, y, z) right-handed.
  const Eigen::Vector3d y_axis = (-(up - up.dot(z) * z)).normalized();
  const Eigen::Vector3d x_axis = y_axis.cross(z);
  Eigen::Matrix3d world_from_cam_rot;
  world_from_cam_rot.col(0) = x_axis;
  world_from_cam_rot.col(1) = y_axis;
  world_from_cam_rot.col(2) = z;
  const Eigen::Matrix3d cam_from_world_rot = world_from_cam_rot.transpose();
  return Rigid3d(Eigen::Quaterniond(cam_from_world_rot).normalized(), -(cam_from_world_rot * eye));
}

void DecomposeProjectionMatrix(const Eigen::Matrix<double, 3, 4>& P, Eigen::Matrix3d* K,
                               Rigid3d* cam_from_world) {
  Require(P.allFinite(), "projection matrix is not finite (NaN or Inf)");
  const Eigen::Matrix3d M = P.leftCols<3>();
  Require(std::abs(M.determinant()) > 1e-12 * std::pow(M.norm(), 3),
          "projection matrix is degenerate (left 3x3 block is singular)");
  // RQ decomposition of M via QR of the flipped transpose.
  Eigen::Matrix3d flip;
  flip << 0, 0, 1, 0, 1, 0, 1, 0, 0;
  const Eigen::Matrix3d Mt = (flip * M).transpose();
  Eigen::HouseholderQR<Eigen::Matrix3d> qr(Mt);
  Eigen::Matrix3d Q = qr.householderQ();
  Eigen::Matrix3d R = qr.matrixQR().triangularView<Eigen::Upper>();
  Eigen::Matrix3d k = flip * R.transpose() * flip;
  Eigen::Matrix3d rot = flip * Q.transpose();
  // Make the diagonal of K positive.
  for (int i = 0; i < 3; ++i) {
    if (k(i, i) < 0) {
      k.col(i) *= -1;
      rot.row(i) *= -1;
    }
  }
  // P is defined up to a scale of either sign: M = s K R with det R = +1 fixes the sign of s.
  double sign = 1.0;
  if (rot.determinant() < 0) {
    rot = -rot;
    sign = -1.0;
  }
  const double scale = sign * k(2, 2);
  k /= k(2, 2);
  const Eigen::Vector3d t = k.inverse() * P.col(3) / scale;
  std::string why;
  // (not Require(check(&why), msg + why): argument evaluation order would leave `why` empty)
  if (!IsRotationMatrix(rot, 1e-6, &why)) throw Error("projection matrix decomposition: " + why);
  *K = k;
  *cam_from_world = Rigid3d(Eigen::Quaterniond(rot).normalized(), t);
}

}  // namespace fvg
