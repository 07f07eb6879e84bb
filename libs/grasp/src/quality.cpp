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

// Keeps the part of `polygon` with m . (x - q) <= 0 (Sutherland-Hodgman, one half-plane).
void ClipHalfPlane(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& m, const Eigen::Vector2d& q,
                   std::vector<Eigen::Vector2d>* out) {
  out->clear();
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[(i + 1) % n];
    const double da = m.dot(a - q);
    const double db = m.dot(b - q);
    if (da <= 0) out->push_back(a);
    if ((da < 0 && db > 0) || (da > 0 && db < 0)) out->push_back(a + (b - a) * (da / (da - db)));
  }
}

double PolygonArea(const std::vector<Eigen::Vector2d>& polygon) {
  double twice = 0.0;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const auto& a = polygon[i];
    const auto& b = polygon[(i + 1) % polygon.size()];
    twice += a.x() * b.y() - a.y() * b.x();
  }
  return 0.5 * twice;
}

}  // namespace

double AngleBetweenDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kRad2Deg;
}

void GraspGeometryEvaluator::Indices(const Eigen::Vector3d* positions, const Eigen::Vector3d* normals, int n,
                                     GraspGeometry* out, double collinear_tolerance) {
  Require(n >= 3, "EvaluateGraspGeometry: at least three contacts, each with a normal");
  GraspGeometry& g = *out;
  g.degenerate = true;
  g.plane_normal.setZero();
  g.cei_deg = 0.0;
  g.eegi_deg = 0.0;
  g.prism_bounded = false;
  g.prism_area = 0.0;
  g.prism_vertices.clear();
  count_ = 0;
  projection_defined_ = false;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) centroid += positions[i];
  centroid /= n;
  g.plane_point = centroid;
  double longest2 = 0.0;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) longest2 = std::max(longest2, (positions[i] - positions[j]).squaredNorm());
  if (longest2 <= 0.0) return;

  Eigen::Vector3d u;
  if (n == 3) {
    const Eigen::Vector3d cross = (positions[1] - positions[0]).cross(positions[2] - positions[0]);
    if (0.5 * cross.norm() <= collinear_tolerance * longest2) return;
    u = cross.normalized();
  } else {
    Eigen::Matrix<double, Eigen::Dynamic, 3> centred(n, 3);
    for (int i = 0; i < n; ++i) centred.row(i) = (positions[i] - centroid).transpose();
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(centred, Eigen::ComputeFullV);
    const auto& s = svd.singularValues();
    if (s[1] * s[1] <= collinear_tolerance * longest2) return;
    u = svd.matrixV().col(2).normalized();
  }
  g.degenerate = false;
  g.plane_normal = u;

  // CEI
  double cei = 0.0;
  for (int j = 0; j < n; ++j) cei += std::abs(AngleBetweenDeg(normals[j], u) - 90.0);
  g.cei_deg = cei / n;

  // Projected normals in plane coordinates (e1, e2, u right-handed).
  const Eigen::Vector3d e1 = (std::abs(u.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY())
                                 .cross(u).normalized();
  const Eigen::Vector3d e2 = u.cross(e1);
  m_.resize(n);
  q_.resize(n);
  bool projection_defined = true;
  for (int j = 0; j < n; ++j) {
    const Eigen::Vector2d mj(normals[j].dot(e1), normals[j].dot(e2));
    if (mj.norm() < 1e-9) projection_defined = false;
    m_[j] = mj.norm() > 0 ? mj.normalized() : mj;
    q_[j] = Eigen::Vector2d((positions[j] - centroid).dot(e1), (positions[j] - centroid).dot(e2));
  }
  if (!projection_defined) {  // a normal along the plane normal: no direction in the plane
    g.eegi_deg = 180.0;
    return;
  }

  // EEGI
  if (n == 3) {
    double eegi = 0.0;
    for (int a = 0; a < 3; ++a) {
      const int b = (a + 1) % 3;
      const double beta =
          std::atan2(std::abs(m_[a].x() * m_[b].y() - m_[a].y() * m_[b].x()), m_[a].dot(m_[b])) * kRad2Deg;
      eegi += std::abs(beta - 120.0);
    }
    g.eegi_deg = eegi / 3.0;
  } else {
    angles_.resize(n);
    for (int j = 0; j < n; ++j) angles_[j] = std::atan2(m_[j].y(), m_[j].x()) * kRad2Deg;
    std::sort(angles_.begin(), angles_.end());
    const double ideal = 360.0 / n;
    double eegi = 0.0;
    for (int j = 0; j < n; ++j) {
      const double gap = j + 1 < n ? angles_[j + 1] - angles_[j] : angles_[0] + 360.0 - angles_[j];
      eegi += std::abs(gap - ideal);
    }
    g.eegi_deg = eegi / n;
  }
  count_ = n;
  projection_defined_ = true;
  scale_ = std::sqrt(longest2);
  centroid_ = centroid;
  e1_ = e1;
  e2_ = e2;
}

void GraspGeometryEvaluator::Prism(GraspGeometry* out, bool with_vertices) {
  GraspGeometry& g = *out;
  g.prism_bounded = false;
  g.prism_area = 0.0;
  g.prism_vertices.clear();
  if (!projection_defined_) return;  // degenerate, or a normal along the plane normal
  // Outer polygon: clip a large square by each contact's half-plane.
  const double half = 1e3 * scale_;
  polygon_.assign({{-half, -half}, {half, -half}, {half, half}, {-half, half}});
  for (int j = 0; j < count_ && !polygon_.empty(); ++j) {
    ClipHalfPlane(polygon_, m_[j], q_[j], &clipped_);
    polygon_.swap(clipped_);
  }
  if (polygon_.size() < 3) {  // empty: cannot happen for contacts on a convex curve, kept for safety
    g.prism_bounded = true;
    g.prism_area = 0.0;
    return;
  }
  bool bounded = true;
  for (const auto& v : polygon_) {
    if (std::abs(v.x()) > 0.999 * half || std::abs(v.y()) > 0.999 * half) bounded = false;
  }
  g.prism_bounded = bounded;
  if (bounded) {
    g.prism_area = std::abs(PolygonArea(polygon_));
    if (with_vertices)
      for (const auto& v : polygon_) g.prism_vertices.push_back(centroid_ + v.x() * e1_ + v.y() * e2_);
  }
}

GraspGeometry EvaluateGraspGeometry(const std::vector<Eigen::Vector3d>& positions,
                                    const std::vector<Eigen::Vector3d>& normals, double collinear_tolerance) {
  Require(positions.size() >= 3 && positions.size() == normals.size(),
          "EvaluateGraspGeometry: at least three contacts, each with a normal");
  GraspGeometryEvaluator evaluator;
  GraspGeometry g;
  evaluator.Indices(positions.data(), normals.data(), static_cast<int>(positions.size()), &g, collinear_tolerance);
  evaluator.Prism(&g, true);
  return g;
}

}  // namespace fvg
