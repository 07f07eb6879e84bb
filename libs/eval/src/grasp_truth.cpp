#include "fvg/eval/grasp_truth.h"

#include <cmath>
#include <map>

#include "fvg/core/error.h"

namespace fvg {

MeshTrueSurface::MeshTrueSurface(const TriangleMesh& mesh, std::string source)
    : distance_(std::make_shared<MeshDistance>(mesh)),
      orientation_(mesh.SignedVolume() < 0.0 ? -1.0 : 1.0),
      source_(std::move(source)) {
  std::map<std::array<double, 3>, int> welded;
  std::vector<int> weld(mesh.vertices.size());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3d& v = mesh.vertices[i];
    const auto [it, added] = welded.emplace(std::array<double, 3>{v.x(), v.y(), v.z()}, static_cast<int>(vertices_.size()));
    if (added) vertices_.push_back(v);
    weld[i] = it->second;
  }
  vertex_faces_.resize(vertices_.size());
  for (const auto& f : mesh.faces) {
    const std::array<int, 3> w{weld[f[0]], weld[f[1]], weld[f[2]]};
    const Eigen::Vector3d& a = vertices_[w[0]];
    const Eigen::Vector3d& b = vertices_[w[1]];
    const Eigen::Vector3d& c = vertices_[w[2]];
    const Eigen::Vector3d n = orientation_ * (b - a).cross(c - a);
    face_normals_.push_back(n.norm() > 0.0 ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::Zero());
    std::array<double, 3> angles{};
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d u = vertices_[w[(k + 1) % 3]] - vertices_[w[k]];
      const Eigen::Vector3d v = vertices_[w[(k + 2) % 3]] - vertices_[w[k]];
      angles[k] = std::atan2(u.cross(v).norm(), u.dot(v));
    }
    face_angles_.push_back(angles);
    for (int k = 0; k < 3; ++k) vertex_faces_[w[k]].push_back(static_cast<int>(faces_.size()));
    faces_.push_back(w);
  }
}

// The closest point's feature by its barycentric coordinates in `face`: inside the face its
// normal; on an edge the sum of the normals of the faces sharing it; at a vertex the sum of the
// normals around it weighted by their angles there. Outside a closed surface, (p - point) has a
// positive dot product with this pseudo-normal; inside, negative.
Eigen::Vector3d MeshTrueSurface::PseudoNormal(int face, const Eigen::Vector3d& point) const {
  const auto& f = faces_[face];
  const Eigen::Vector3d& a = vertices_[f[0]];
  const Eigen::Vector3d e1 = vertices_[f[1]] - a, e2 = vertices_[f[2]] - a, d = point - a;
  const double d11 = e1.dot(e1), d12 = e1.dot(e2), d22 = e2.dot(e2), det = d11 * d22 - d12 * d12;
  if (!(det > 0.0)) return face_normals_[face];
  const double v = (d22 * d.dot(e1) - d12 * d.dot(e2)) / det, w = (d11 * d.dot(e2) - d12 * d.dot(e1)) / det;
  const std::array<double, 3> bary{1.0 - v - w, v, w};
  constexpr double kOnFeature = 1e-9;
  std::array<int, 3> at{};  // at[k]: the point is on the side opposite corner k (coordinate k is 0)
  int zeros = 0;
  for (int k = 0; k < 3; ++k) zeros += (at[k] = bary[k] <= kOnFeature);
  if (zeros == 0) return face_normals_[face];
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  if (zeros == 1) {  // an edge: the two corners with a nonzero coordinate
    const int p0 = at[0] ? f[1] : f[0], p1 = at[2] ? f[1] : f[2];
    for (const int g : vertex_faces_[p0]) {
      const auto& h = faces_[g];
      if (h[0] == p1 || h[1] == p1 || h[2] == p1) sum += face_normals_[g];
    }
  } else {  // a vertex: the corner whose coordinate is not zero
    const int corner = !at[0] ? 0 : (!at[1] ? 1 : 2);
    const int vertex = f[corner];
    for (const int g : vertex_faces_[vertex]) {
      const auto& h = faces_[g];
      const int k = h[0] == vertex ? 0 : (h[1] == vertex ? 1 : 2);
      sum += face_angles_[g][k] * face_normals_[g];
    }
  }
  return sum.norm() > 0.0 ? sum : face_normals_[face];
}

TrueSurfacePoint MeshTrueSurface::Closest(const Eigen::Vector3d& p) const {
  int face = -1;
  TrueSurfacePoint q;
  q.point = distance_->ClosestPoint(p, &face);
  q.normal = face_normals_.at(face);
  const Eigen::Vector3d d = p - q.point;
  if (!(q.normal.squaredNorm() > 0.0))  // a degenerate triangle: the direction to the query point
    q.normal = d.norm() > 0.0 ? Eigen::Vector3d(d.normalized()) : Eigen::Vector3d::UnitZ();
  q.side = d.dot(PseudoNormal(face, q.point)) >= 0.0 ? 1 : -1;
  return q;
}

TrueSurfaceQuery MeshTrueSurface::Query() const {
  return [this](const Eigen::Vector3d& p) { return Closest(p); };
}

GroundTruthScore ScorePlanOnMesh(const PlannerResult& result, const MeshTrueSurface& truth, const HandModel& hand,
                                 const LocalPlannerOptions& options, const TrajectoryOptions& trajectory,
                                 GroundTruthOptions ground_truth) {
  Require(result.torque_scale > 0.0, "ground truth: the plan has no torque scale (the planner did not finish)");
  WrenchQualityOptions wrench = options.wrench;
  wrench.torque_scale = result.torque_scale;
  ground_truth.pad_radius.clear();
  for (const FingerModel& finger : hand.fingers) ground_truth.pad_radius.push_back(finger.link_radius);
  ground_truth.approach_distance = trajectory.floating_distance;
  GroundTruthScore score = ScoreGraspOnGroundTruth(result.grasp, truth.Query(), result.center, wrench, ground_truth);
  score.source = truth.source();
  return score;
}

}  // namespace fvg
