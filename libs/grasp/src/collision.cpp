#include "fvg/grasp/collision.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "fvg/hand/kinematics.h"

namespace fvg {

double PointSegmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double length2 = ab.squaredNorm();
  double t = length2 > 0.0 ? (p - a).dot(ab) / length2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

double SegmentSegmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                              const Eigen::Vector3d& q1) {
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  constexpr double kTiny = 1e-24;
  double s = 0.0, t = 0.0;
  if (a <= kTiny && e <= kTiny) return r.norm();
  if (a <= kTiny) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kTiny) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2);
      const double denom = a * e - b * b;
      s = denom > kTiny ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p0 + s * d1) - (q0 + t * d2)).norm();
}

Eigen::Vector3d FingerCapsules::SurfaceEnd(int segment) const {
  const Eigen::Vector3d& a = points[segment];
  const Eigen::Vector3d& b = points[segment + 1];
  if (segment + 1 != static_cast<int>(points.size()) - 1 || tip_length <= 0.0) return b;
  const double length = (b - a).norm();
  if (length <= tip_length) return a;
  return b + (a - b) * (tip_length / length);
}

FingerCapsules MakeFingerCapsules(const FingerModel& finger, const Rigid3d& world_from_palm, const Eigen::VectorXd& q) {
  FingerCapsules capsules;
  capsules.points = FingerSkeleton(finger, world_from_palm, q);
  capsules.radius = finger.link_radius;
  capsules.tip_length = finger.tip_length;
  for (const auto& p : capsules.points) capsules.box.extend(p);
  capsules.box.min().array() -= capsules.radius;
  capsules.box.max().array() += capsules.radius;
  return capsules;
}

double CapsulesClearance(const FingerCapsules& a, const FingerCapsules& b, double stop_below) {
  const double radii = a.radius + b.radius;
  if (std::isfinite(stop_below)) {
    // The capsules lie inside their boxes: the gap between the boxes bounds the clearance below.
    const Eigen::Vector3d gap = (a.box.min() - b.box.max()).cwiseMax(b.box.min() - a.box.max()).cwiseMax(0.0);
    const double box_gap = gap.norm();
    if (box_gap > 0.0 && box_gap >= stop_below) return box_gap;
  }
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < a.segments(); ++i)
    for (int j = 0; j < b.segments(); ++j) {
      const double d = SegmentSegmentDistance(a.points[i], a.points[i + 1], b.points[j], b.points[j + 1]) - radii;
      best = std::min(best, d);
      if (best < stop_below) return best;
    }
  return best;
}

void PointGrid::Build(const std::vector<Eigen::Vector3d>& points, const std::vector<char>& use, double cell) {
  sorted_.clear();
  nx_ = ny_ = nz_ = 0;
  Eigen::AlignedBox3d box;
  std::size_t count = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!use.empty() && !use[i]) continue;
    box.extend(points[i]);
    ++count;
  }
  if (count == 0) return;
  cell_ = cell > 0.0 ? cell : 1.0;
  // Not more cells than about the points (counting sort over the cells stays O(points)), and at
  // most ~4M.
  const Eigen::Vector3d extent = box.max() - box.min();
  const double limit = std::min(4e6, std::max(64.0, 8.0 * static_cast<double>(count)));
  while ((extent.array() / cell_ + 1.0).prod() > limit) cell_ *= 1.5;
  origin_ = box.min();
  nx_ = static_cast<int>(extent.x() / cell_) + 1;
  ny_ = static_cast<int>(extent.y() / cell_) + 1;
  nz_ = static_cast<int>(extent.z() / cell_) + 1;
  const std::size_t cells = static_cast<std::size_t>(nx_) * ny_ * nz_;
  start_.assign(cells + 1, 0);
  cell_of_.clear();
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!use.empty() && !use[i]) continue;
    const Eigen::Vector3d r = (points[i] - origin_) / cell_;
    const int x = std::min(nx_ - 1, static_cast<int>(r.x()));
    const int y = std::min(ny_ - 1, static_cast<int>(r.y()));
    const int z = std::min(nz_ - 1, static_cast<int>(r.z()));
    const int c = (z * ny_ + y) * nx_ + x;
    cell_of_.push_back(c);
    ++start_[c + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
  sorted_.resize(count);
  fill_.assign(start_.begin(), start_.end() - 1);
  std::size_t k = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!use.empty() && !use[i]) continue;
    sorted_[fill_[cell_of_[k++]]++] = points[i];
  }
}

double PointGrid::SegmentClearance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius, double horizon,
                                   double stop_below) const {
  if (sorted_.empty()) return horizon;
  const double reach = radius + horizon;
  const Eigen::Vector3d lo = (a.cwiseMin(b).array() - reach).matrix();
  const Eigen::Vector3d hi = (a.cwiseMax(b).array() + reach).matrix();
  const int x0 = std::max(0, static_cast<int>(std::floor((lo.x() - origin_.x()) / cell_)));
  const int y0 = std::max(0, static_cast<int>(std::floor((lo.y() - origin_.y()) / cell_)));
  const int z0 = std::max(0, static_cast<int>(std::floor((lo.z() - origin_.z()) / cell_)));
  const int x1 = std::min(nx_ - 1, static_cast<int>(std::floor((hi.x() - origin_.x()) / cell_)));
  const int y1 = std::min(ny_ - 1, static_cast<int>(std::floor((hi.y() - origin_.y()) / cell_)));
  const int z1 = std::min(nz_ - 1, static_cast<int>(std::floor((hi.z() - origin_.z()) / cell_)));
  // Squared distances to the segment a + t (b - a), t in [0, 1].
  const Eigen::Vector3d ab = b - a;
  const double length2 = ab.squaredNorm();
  const double inverse = length2 > 0.0 ? 1.0 / length2 : 0.0;
  auto distance2 = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d ap = p - a;
    const double t = std::clamp(ap.dot(ab) * inverse, 0.0, 1.0);
    return (ap - t * ab).squaredNorm();
  };
  double best = horizon;  // clearance: distance - radius
  double best_distance = std::max(0.0, best + radius);  // the distance it stands for
  double best2 = best_distance * best_distance;
  const double half_diagonal = 0.5 * std::sqrt(3.0) * cell_;
  for (int z = z0; z <= z1; ++z)
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const int c = (z * ny_ + y) * nx_ + x;
        const int begin = start_[c], end = start_[c + 1];
        if (begin == end) continue;
        const Eigen::Vector3d centre = origin_ + cell_ * Eigen::Vector3d(x + 0.5, y + 0.5, z + 0.5);
        const double reject = best_distance + half_diagonal;
        if (distance2(centre) >= reject * reject) continue;
        for (int k = begin; k < end; ++k) {
          const double d2 = distance2(sorted_[k]);
          if (d2 < best2) {
            best2 = d2;
            best_distance = std::sqrt(d2);
            best = best_distance - radius;
            if (best < stop_below) return best;
          }
        }
      }
  return best;
}

double LinkSurfaceClearance(const FingerCapsules& links, const PointGrid& surface, double horizon,
                            double stop_below) {
  double best = horizon;
  for (int s = 0; s < links.segments(); ++s) {
    const Eigen::Vector3d end = links.SurfaceEnd(s);
    if ((end - links.points[s]).squaredNorm() <= 0.0 && s + 1 == links.segments()) continue;  // all pad
    best = std::min(best, surface.SegmentClearance(links.points[s], end, links.radius, best, stop_below));
    if (best < stop_below) return best;
  }
  return best;
}

}  // namespace fvg
