#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "fvg/grasp/collision.h"
#include "fvg/grasp/normals.h"
#include "fvg/grasp/planner.h"
#include "fvg/grasp/synthetic.h"

namespace fvg {
namespace {

TEST(CollisionTest, DistancesWorkedByHand) {
  const Eigen::Vector3d o(0, 0, 0), x(1, 0, 0);
  EXPECT_NEAR(PointSegmentDistance({0.5, 2, 0}, o, x), 2.0, 1e-15);        // above the middle
  EXPECT_NEAR(PointSegmentDistance({-3, 4, 0}, o, x), 5.0, 1e-15);         // beyond an end: to the end
  EXPECT_NEAR(SegmentSegmentDistance(o, x, {0, 1, 0}, {1, 1, 0}), 1.0, 1e-15);   // parallel
  EXPECT_NEAR(SegmentSegmentDistance(o, x, {0.5, -1, 2}, {0.5, 1, 2}), 2.0, 1e-15);  // skew, perpendicular
  EXPECT_NEAR(SegmentSegmentDistance(o, x, {0.5, -1, 0}, {0.5, 1, 0}), 0.0, 1e-15);  // crossing
  EXPECT_NEAR(SegmentSegmentDistance(o, x, {2, 0, 0}, {3, 0, 0}), 1.0, 1e-15);   // collinear, apart
  EXPECT_NEAR(SegmentSegmentDistance(o, x, {4, 3, 0}, {4, 3, 0}), std::hypot(3.0, 3.0), 1e-15);  // a point
}

TEST(CollisionTest, PointGridAgreesWithBruteForce) {
  std::mt19937 random(3);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  std::vector<Eigen::Vector3d> points(3000);
  for (auto& p : points) p = Eigen::Vector3d(u(random), u(random), u(random));
  std::vector<char> use(points.size(), 1);
  for (std::size_t i = 0; i < use.size(); i += 3) use[i] = 0;  // every third point left out
  PointGrid grid;
  grid.Build(points, use, 0.016);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d a(u(random), u(random), u(random)), b(u(random), u(random), u(random));
    const double radius = 0.008, horizon = 0.02;
    double truth = horizon;
    for (std::size_t i = 0; i < points.size(); ++i)
      if (use[i]) truth = std::min(truth, PointSegmentDistance(points[i], a, b) - radius);
    EXPECT_NEAR(grid.SegmentClearance(a, b, radius, horizon), truth, 1e-15) << trial;
    // Stopping at the first contact: below zero exactly when the truth is.
    EXPECT_EQ(grid.SegmentClearance(a, b, radius, horizon, 0.0) < 0.0, truth < 0.0) << trial;
  }
}

// Two fingers of the default hand bent so that their tips meet under the palm: their distal
// capsules intersect; straight down, they are the base distance apart minus both radii.
TEST(CollisionTest, FingersOfTheHandAgainstEachOther) {
  const HandModel hand = MakeTriFingerHand();
  const Rigid3d palm;  // identity: fingers hang along -z
  const FingerModel& f0 = hand.fingers[0];
  const FingerModel& f1 = hand.fingers[1];
  const FingerCapsules straight0 = MakeFingerCapsules(f0, palm, Eigen::Vector3d::Zero());
  const FingerCapsules straight1 = MakeFingerCapsules(f1, palm, Eigen::Vector3d::Zero());
  // Bases 0.04 from the palm centre, 120 deg apart: 0.04 sqrt(3) apart, vertical links.
  EXPECT_NEAR(CapsulesClearance(straight0, straight1), 0.04 * std::sqrt(3.0) - 2 * f0.link_radius, 1e-12);
  EXPECT_GT(CapsulesClearance(straight0, straight1, 0.0), 0.0);
  // Both tips to the palm axis 0.2 below the palm (inward bends): they touch there.
  const Eigen::Vector3d meet(0, 0, -0.2);
  const IkResult a = SolveFingerIk(f0, palm, meet, f0.rest);
  const IkResult b = SolveFingerIk(f1, palm, meet, f1.rest);
  ASSERT_TRUE(a.ok() && b.ok());
  const FingerCapsules bent0 = MakeFingerCapsules(f0, palm, a.joints), bent1 = MakeFingerCapsules(f1, palm, b.joints);
  EXPECT_LT(CapsulesClearance(bent0, bent1), -2 * f0.link_radius + 1e-3);
  EXPECT_LT(CapsulesClearance(bent0, bent1, 0.0), 0.0);
}

// A surface point on a finger link fails the grasp with link_surface; on the fingertip pad or
// 2 cm away from the link it does not.
TEST(CollisionTest, ASurfacePointOnALinkFailsTheContact) {
  const AnalyticShape sphere = AnalyticShape::Sphere(Eigen::Vector3d(0, 0, 0.06), 0.06);
  const SurfaceSnapshot s = SampleShapeSnapshot(sphere, MakeSphereGridTopology(12));
  const HandModel hand = MakeTriFingerHand();
  LocalGraspPlanner planner(hand);
  ASSERT_TRUE(planner.Initialize(s));
  const Rigid3d palm = planner.Result().palm.world_from_palm;
  const Grasp target = planner.Result().grasp;
  ASSERT_TRUE(target.acceptable) << target.RejectionName();
  const FingerCapsules links = MakeFingerCapsules(hand.fingers[0], palm, target.contacts[0].joints);
  const int segments = links.segments();
  ASSERT_GE(segments, 2);
  const Eigen::Vector3d& joint = links.points[segments - 1];  // the last joint
  const Eigen::Vector3d& tip = links.points[segments];
  const Eigen::Vector3d along = (joint - tip).normalized();
  auto with_point = [&](const Eigen::Vector3d& extra, const LocalPlannerOptions& options) {
    SurfaceSnapshot more = s;
    auto topology = std::make_shared<SurfaceTopology>(*s.topology);
    topology->directions.push_back((extra - s.center).normalized());
    topology->neighbors.push_back({-1, -1, -1, -1, -1, -1, -1, -1});
    more.topology = topology;
    more.positions.push_back(extra);
    more.states.push_back(PointState::kFixed);
    const auto normals = EstimateOutwardNormals(more.positions, more.topology->directions);
    return EvaluateGraspOnSurface(hand, palm, more, normals, target.indices(), options);
  };
  // Halfway up the distal link: inside its capsule.
  const Grasp hit = with_point(tip + 0.06 * along, planner.options());
  EXPECT_EQ(hit.RejectionName(), "link_surface");
  EXPECT_LT(hit.contacts[0].link_surface_clearance, 0.0);
  // On the pad (1 cm from the tip) the surface may touch the finger.
  const Grasp pad = with_point(tip + 0.01 * along, planner.options());
  EXPECT_NE(pad.RejectionName(), "link_surface");
  // 2 cm off the link axis: clear.
  const Eigen::Vector3d side = along.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Grasp clear = with_point(tip + 0.06 * along + 0.02 * side, planner.options());
  EXPECT_TRUE(clear.acceptable) << clear.RejectionName();
  // Without link tests the point on the link passes.
  LocalPlannerOptions off = planner.options();
  off.check_link_collisions = false;
  const Grasp free = with_point(tip + 0.06 * along, off);
  EXPECT_TRUE(free.acceptable) << free.RejectionName();
}

}  // namespace
}  // namespace fvg
