#include <gtest/gtest.h>

#include <algorithm>

#include "fvg/grasp/synthetic.h"
#include "fvg/grasp/trajectory.h"
#include "fvg_test.h"

namespace fvg {
namespace {

TEST(TrajectoryTest, LowPassFilterKeepsTheEndsAndSmoothsAZigZag) {
  std::vector<Eigen::Vector3d> zigzag;
  for (int i = 0; i < 9; ++i) zigzag.emplace_back(i, (i % 2) ? 1.0 : -1.0, 0);
  const auto smooth = LowPassFilter(zigzag, 1);
  EXPECT_EQ(smooth.front(), zigzag.front());
  EXPECT_EQ(smooth.back(), zigzag.back());
  // Interior: the average of (-1, 1, -1) or (1, -1, 1) is -1/3 or 1/3 in y; x is unchanged (linear).
  for (int i = 1; i < 8; ++i) {
    EXPECT_NEAR(std::abs(smooth[i].y()), 1.0 / 3.0, 1e-12);
    EXPECT_NEAR(smooth[i].x(), i, 1e-12);
  }
}

TEST(TrajectoryTest, FingersFloatAtDeltaAndEndExactlyOnTheContacts) {
  const AnalyticShape shape = AnalyticShape::Ellipsoid(Eigen::Vector3d(0, 0, 0.05), Eigen::Vector3d(0.06, 0.045, 0.05));
  const auto sequence = MakeCompressionSequence(SampleShapeSnapshot(shape, MakeSphereGridTopology(12)), 0.07, 8);
  LocalGraspPlanner planner(MakeTriFingerHand());
  ASSERT_TRUE(planner.Initialize(sequence.front()));
  for (const auto& s : sequence) planner.Update(s);
  TrajectoryOptions options;
  options.floating_distance = 0.012;
  const auto trajectories = PlanFingerTrajectories(planner.Result(), planner.hand(), options);
  ASSERT_EQ(trajectories.size(), 3u);
  for (std::size_t f = 0; f < 3; ++f) {
    const auto& t = trajectories[f];
    const auto& contact = planner.Result().grasp.contacts[f];
    ASSERT_EQ(t.filtered.size(), t.via_points.size());
    ASSERT_EQ(t.floating.size(), t.via_points.size());
    // The paper's order: filter the via points, then float: every floating point is exactly
    // delta_f from the filtered path along its unit (filtered) normal.
    EXPECT_EQ(t.filtered, LowPassFilter(t.via_points, options.smoothing_half_window));
    for (std::size_t i = 0; i < t.floating.size(); ++i) {
      EXPECT_NEAR(t.filtered_normals[i].norm(), 1.0, 1e-12);
      EXPECT_NEAR((t.floating[i] - t.filtered[i]).norm(), 0.012, 1e-12);
      EXPECT_NEAR((t.floating[i] - t.filtered[i]).dot(t.filtered_normals[i]), 0.012, 1e-12);
    }
    const auto path = t.Path();
    EXPECT_LT((path.back() - contact.position).norm(), 1e-12);  // final point exact
    // The approach starts delta_f above the final contact along its normal, and stays on that line.
    EXPECT_LT((t.approach.front() - (contact.position + 0.012 * contact.normal.normalized())).norm(), 1e-12);
    for (const auto& q : t.approach)
      EXPECT_LT((q - contact.position).cross(contact.normal).norm(), 1e-12);
  }
  testing::TempDir dir;
  WriteTrajectories(dir.path(), trajectories, options);
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "trajectories.json"));
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "trajectory_finger_0.ply"));
  const Json json = ReadJsonFile(dir.path() / "trajectories.json");
  EXPECT_EQ(json["fingers"].size(), 3u);
}

}  // namespace
}  // namespace fvg

namespace fvg {
namespace {

TEST(KnnTopologyTest, RingsOfAGridAreItsNeighbours) {
  // On a cube-sphere grid the 8 nearest points of a face-interior point are exactly its ring.
  auto grid = MakeSphereGridTopology(8);
  std::vector<Eigen::Vector3d> points;
  for (const auto& d : grid->directions) points.push_back(0.05 * d);
  auto knn = MakeKnnTopology(points, Eigen::Vector3d::Zero());
  const int interior = 3 * 8 + 3;  // face 0, row 3, column 3
  std::vector<int> a(grid->neighbors[interior].begin(), grid->neighbors[interior].end());
  std::vector<int> b(knn->neighbors[interior].begin(), knn->neighbors[interior].end());
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  EXPECT_EQ(a, b);
}

}  // namespace
}  // namespace fvg
