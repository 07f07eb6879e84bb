#pragma once
// Finger links as capsules (a segment and a radius, FingerModel::link_radius) tested against the
// sampled surface and against each other (the planner's link_surface and link_collision
// criteria, fvg/grasp/criteria.h).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <vector>

#include "fvg/core/rigid3.h"
#include "fvg/hand/hand.h"

namespace fvg {

// Closest distances (Ericson, Real-Time Collision Detection, 5.1.2 and 5.1.9).
double PointSegmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b);
double SegmentSegmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                              const Eigen::Vector3d& q1);

// A finger's links at one configuration: the segments between consecutive skeleton points
// (FingerSkeleton: base, joints, tip), each a capsule of `radius`.
struct FingerCapsules {
  std::vector<Eigen::Vector3d> points;
  double radius = 0.0;
  double tip_length = 0.0;  // the fingertip pad: the end of the last segment not tested against the surface
  Eigen::AlignedBox3d box;  // every capsule
  int segments() const { return points.size() < 2 ? 0 : static_cast<int>(points.size()) - 1; }
  // End of segment i as tested against the surface (the last one stops tip_length before the tip).
  Eigen::Vector3d SurfaceEnd(int segment) const;
};
FingerCapsules MakeFingerCapsules(const FingerModel& finger, const Rigid3d& world_from_palm, const Eigen::VectorXd& q);

// Smallest distance between the two fingers' link axes minus both radii (< 0: they intersect).
// With a finite `stop_below` only the side of stop_below is exact (enough to accept or reject):
// a result below it means the clearance is below it (the first such pair), a result at or above
// it that the clearance is at least that (a lower bound from the bounding boxes).
double CapsulesClearance(const FingerCapsules& a, const FingerCapsules& b,
                         double stop_below = -std::numeric_limits<double>::infinity());

// A uniform grid over a point set for capsule queries, rebuilt per surface (counting sort, O(n)).
class PointGrid {
 public:
  // Indexes points[i] for every i with use[i] != 0 (use empty: every point). `cell` in metres.
  void Build(const std::vector<Eigen::Vector3d>& points, const std::vector<char>& use, double cell);
  bool empty() const { return sorted_.empty(); }
  double cell() const { return cell_; }
  // min over indexed points p of |p - segment(a, b)| - radius, considering only points closer
  // than radius + horizon (returns horizon when there are none). Returns at the first value
  // below `stop_below`.
  double SegmentClearance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius, double horizon,
                          double stop_below = -std::numeric_limits<double>::infinity()) const;

 private:
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double cell_ = 1.0;
  int nx_ = 0, ny_ = 0, nz_ = 0;
  std::vector<int> start_;               // per cell, into sorted_ (size cells + 1)
  std::vector<Eigen::Vector3d> sorted_;  // indexed points ordered by cell
  std::vector<int> cell_of_, fill_;      // Build's scratch, kept to avoid reallocating
};

// Clearance of a finger's links to the indexed surface points, the fingertip pad excluded
// (min over segments of PointGrid::SegmentClearance; horizon as there).
double LinkSurfaceClearance(const FingerCapsules& links, const PointGrid& surface, double horizon,
                            double stop_below = -std::numeric_limits<double>::infinity());

}  // namespace fvg
