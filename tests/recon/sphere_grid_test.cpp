#include "fvg/recon/sphere_grid.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "fvg/core/error.h"

namespace fvg {
namespace {

TEST(SphereGrid, ResolutionForCount) {
  EXPECT_EQ(CubeSphereResolutionForCount(6000), 32);  // 6 * 32^2 = 6144
  EXPECT_EQ(CubeSphereResolutionForCount(1500), 16);
  EXPECT_EQ(CubeSphereResolutionForCount(24000), 63);
  EXPECT_EQ(CubeSphereResolutionForCount(1), 2);
  EXPECT_THROW(CubeSphereResolutionForCount(0), Error);
  EXPECT_THROW(MakeCubeSphereTopology(1), Error);
}

class SphereGridN : public ::testing::TestWithParam<int> {};

TEST_P(SphereGridN, CountsDirectionsAndRings) {
  const int n = GetParam();
  const SurfaceTopology t = MakeCubeSphereTopology(n);
  ASSERT_EQ(t.size(), static_cast<std::size_t>(6 * n * n));
  EXPECT_EQ(t.grid_resolution, n);
  // Nominal spacing: the sphere's area shared by 6 N^2 points.
  const double spacing = std::sqrt(4.0 * M_PI / (6.0 * n * n));
  int rings_of_7 = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_NEAR(t.directions[i].norm(), 1.0, 1e-12);
    EXPECT_EQ(CubeSphereIndexFromDirection(t.directions[i], n), static_cast<int>(i));
    int count = 0;
    for (int j : t.neighbors[i]) {
      if (j < 0) continue;
      ++count;
      ASSERT_LT(j, static_cast<int>(t.size()));
      EXPECT_NE(j, static_cast<int>(i));
      // Symmetric relation.
      const auto& back = t.neighbors[j];
      EXPECT_NE(std::find(back.begin(), back.end(), static_cast<int>(i)), back.end()) << i << " -> " << j;
      // Close: at most a diagonal step of the grid (generous bound for the equiangular map).
      const double angle = std::acos(std::clamp(t.directions[i].dot(t.directions[j]), -1.0, 1.0));
      EXPECT_LT(angle, 2.2 * spacing) << i << " -> " << j;
    }
    ASSERT_TRUE(count == 8 || count == 7) << "point " << i << " has " << count << " neighbours";
    if (count == 7) {
      ++rings_of_7;
      EXPECT_EQ(t.neighbors[i][7], -1);  // padding at the end of the ring
    }
    // Cyclic, counter-clockwise seen from outside: consecutive neighbours turn positively
    // around the outward direction.
    std::vector<int> ring;
    for (int j : t.neighbors[i])
      if (j >= 0) ring.push_back(j);
    double turned = 0.0;
    const Eigen::Vector3d& d = t.directions[i];
    for (std::size_t k = 0; k < ring.size(); ++k) {
      Eigen::Vector3d a = t.directions[ring[k]] - d;
      Eigen::Vector3d b = t.directions[ring[(k + 1) % ring.size()]] - d;
      a -= a.dot(d) * d;
      b -= b.dot(d) * d;
      const double angle = std::atan2(a.cross(b).dot(d), a.dot(b));
      EXPECT_GT(angle, 0.0) << "ring of " << i << " not counter-clockwise at " << k;
      turned += angle;
    }
    EXPECT_NEAR(turned, 2 * M_PI, 1e-9) << "ring of " << i << " does not go around once";
  }
  EXPECT_EQ(rings_of_7, 24);  // 3 cells at each of the 8 cube corners
}

INSTANTIATE_TEST_SUITE_P(Resolutions, SphereGridN, ::testing::Values(2, 3, 8, 17, 32));

TEST(SphereGrid, NearUniformSpacing) {
  const int n = 32;
  const SurfaceTopology t = MakeCubeSphereTopology(n);
  double lo = 1e9, hi = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const int j = t.neighbors[i][0];  // the "right" neighbour (edge-adjacent)
    const double a = std::acos(std::clamp(t.directions[i].dot(t.directions[j]), -1.0, 1.0));
    lo = std::min(lo, a);
    hi = std::max(hi, a);
  }
  // The equiangular cube sphere keeps edge spacing within a factor ~1.4 (a lat-long grid has ~0).
  EXPECT_LT(hi / lo, 1.5);
}

TEST(SphereGrid, RebuildIsIdentical) {
  const SurfaceTopology a = MakeCubeSphereTopology(11);
  const SurfaceTopology b = MakeCubeSphereTopology(11);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.directions[i], b.directions[i]);
    EXPECT_EQ(a.neighbors[i], b.neighbors[i]);
  }
}

TEST(SphereGrid, NormalOfSphereIsRadial) {
  const SurfaceTopology t = MakeCubeSphereTopology(12);
  std::vector<Eigen::Vector3d> pos;
  for (const auto& d : t.directions) pos.push_back(Eigen::Vector3d(1, 2, 3) + 0.3 * d);
  for (std::size_t i = 0; i < t.size(); ++i) {
    const Eigen::Vector3d n = GridNormal(t, pos, static_cast<int>(i), {}, Eigen::Vector3d::UnitZ());
    EXPECT_GT(n.dot(t.directions[i]), 0.995) << i;
  }
}

}  // namespace
}  // namespace fvg
