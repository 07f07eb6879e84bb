#include "fvg/grasp/quality.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "fvg/core/error.h"

namespace fvg {
namespace {

constexpr double kRad2Deg = 180.0 / M_PI;

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  // atan2 form: accurate near 0 and 180 degrees.
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kRad2Deg;
}

using Polygon2 = std::vector<Eigen::Vector2d>;

// Keeps the part of `polygon` with m . (x - q) <= 0 (Sutherland-Hodgman, one half-plane).
Polygon2 ClipHalfPlane(const Polygon2& polygon, const Eigen::Vector2d& m, const Eigen::Vector2d& q) {
  Polygon2 out;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[(i + 1) % n];
    const double da = m.dot(a - q);
    const double db = m.dot(b - q);
    if (da <= 0) out.push_back(a);
    if ((da < 0 && db > 0) || (da > 0 && db < 0)) out.push_back(a + (b - a) * (da / (da - db)));
  }
  return out;
}

double PolygonArea(const Polygon2& polygon) {
  double twice = 0.0;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const auto& a = polygon[i];
    const auto& b = polygon[(i + 1) % polygon.size()];
    twice += a.x() * b.y() - a.y() * b.x();
  }
  return 0.5 * twice;
}

}  // namespace

GraspGeometry EvaluateGraspGeometry(const std::vector<Eigen::Vector3d>& positions,
                                    const std::vector<Eigen::Vector3d>& normals, double collinear_tolerance) {
  Require(positions.size() >= 3 && positions.size() == normals.size(),
          "EvaluateGraspGeometry: at least three contacts, each with a normal");
  GraspGeometry g;
  const int n = static_cast<int>(positions.size());
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : positions) centroid += p;
  centroid /= n;
  g.plane_point = centroid;
  double longest2 = 0.0;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) longest2 = std::max(longest2, (positions[i] - positions[j]).squaredNorm());
  if (longest2 <= 0.0) return g;

  Eigen::Vector3d u;
  if (n == 3) {
    const Eigen::Vector3d cross = (positions[1] - positions[0]).cross(positions[2] - positions[0]);
    if (0.5 * cross.norm() <= collinear_tolerance * longest2) return g;
    u = cross.normalized();
  } else {
    Eigen::Matrix<double, Eigen::Dynamic, 3> centred(n, 3);
    for (int i = 0; i < n; ++i) centred.row(i) = (positions[i] - centroid).transpose();
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(centred, Eigen::ComputeFullV);
    const auto& s = svd.singularValues();
    if (s[1] * s[1] <= collinear_tolerance * longest2) return g;
    u = svd.matrixV().col(2).normalized();
  }
  g.degenerate = false;
  g.plane_normal = u;

  // CEI
  double cei = 0.0;
  for (const auto& nj : normals) cei += std::abs(AngleDeg(nj, u) - 90.0);
  g.cei_deg = cei / n;

  // Projected normals in plane coordinates (e1, e2, u right-handed).
  const Eigen::Vector3d e1 = (std::abs(u.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY())
                                 .cross(u).normalized();
  const Eigen::Vector3d e2 = u.cross(e1);
  std::vector<Eigen::Vector2d> m(n), q(n);
  bool projection_defined = true;
  for (int j = 0; j < n; ++j) {
    const Eigen::Vector2d mj(normals[j].dot(e1), normals[j].dot(e2));
    if (mj.norm() < 1e-9) projection_defined = false;
    m[j] = mj.norm() > 0 ? mj.normalized() : mj;
    q[j] = Eigen::Vector2d((positions[j] - centroid).dot(e1), (positions[j] - centroid).dot(e2));
  }
  if (!projection_defined) {  // a normal along the plane normal: no direction in the plane
    g.eegi_deg = 180.0;
    return g;
  }

  // EEGI
  if (n == 3) {
    double eegi = 0.0;
    for (int a = 0; a < 3; ++a) {
      const int b = (a + 1) % 3;
      const double beta = std::atan2(std::abs(m[a].x() * m[b].y() - m[a].y() * m[b].x()), m[a].dot(m[b])) * kRad2Deg;
      eegi += std::abs(beta - 120.0);
    }
    g.eegi_deg = eegi / 3.0;
  } else {
    std::vector<double> angles(n);
    for (int j = 0; j < n; ++j) angles[j] = std::atan2(m[j].y(), m[j].x()) * kRad2Deg;
    std::sort(angles.begin(), angles.end());
    const double ideal = 360.0 / n;
    double eegi = 0.0;
    for (int j = 0; j < n; ++j) {
      const double gap = j + 1 < n ? angles[j + 1] - angles[j] : angles[0] + 360.0 - angles[j];
      eegi += std::abs(gap - ideal);
    }
    g.eegi_deg = eegi / n;
  }

  // Outer polygon: clip a large square by each contact's half-plane.
  const double scale = std::sqrt(longest2);
  const double half = 1e3 * scale;
  Polygon2 polygon = {{-half, -half}, {half, -half}, {half, half}, {-half, half}};
  for (int j = 0; j < n && !polygon.empty(); ++j) polygon = ClipHalfPlane(polygon, m[j], q[j]);
  if (polygon.size() < 3) {  // empty: cannot happen for contacts on a convex curve, kept for safety
    g.prism_bounded = true;
    g.prism_area = 0.0;
    return g;
  }
  bool bounded = true;
  for (const auto& v : polygon) {
    if (std::abs(v.x()) > 0.999 * half || std::abs(v.y()) > 0.999 * half) bounded = false;
  }
  g.prism_bounded = bounded;
  if (bounded) {
    g.prism_area = std::abs(PolygonArea(polygon));
    for (const auto& v : polygon) g.prism_vertices.push_back(centroid + v.x() * e1 + v.y() * e2);
  }
  return g;
}

}  // namespace fvg
