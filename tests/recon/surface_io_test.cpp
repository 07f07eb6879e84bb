#include "fvg/recon/surface_io.h"

#include <gtest/gtest.h>

#include "fvg/core/error.h"
#include "fvg/recon/sphere_grid.h"
#include "fvg_test.h"

namespace fvg {
namespace {

TEST(SurfaceIo, RoundTripRebuildsTheGrid) {
  testing::TempDir dir;
  SurfaceSnapshot s;
  s.topology = MakeSharedCubeSphereTopology(5);
  s.center = Eigen::Vector3d(0.1, 0.2, 0.3);
  const std::size_t n = s.topology->size();
  for (std::size_t i = 0; i < n; ++i) {
    s.positions.push_back(s.center + (0.05 + 0.001 * (i % 7)) * s.topology->directions[i]);
    s.states.push_back(i % 5 == 0 ? PointState::kLost : PointState::kFixed);
    s.normals.push_back(s.topology->directions[i]);
  }
  const auto path = dir.path() / "surface.ply";
  WriteSurfacePly(path, s);
  const PointCloud cloud = ReadPointCloudPly(path);
  EXPECT_EQ(cloud.size(), n - (n + 4) / 5);  // lost points are left out
  const auto back = ReadSurfacePly(path, &s.center);
  ASSERT_EQ(back->topology->size(), n);
  EXPECT_EQ(back->topology->neighbors, s.topology->neighbors);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(back->states[i], s.states[i]);
    if (s.states[i] == PointState::kFixed) EXPECT_LT((back->positions[i] - s.positions[i]).norm(), 1e-6);
  }
}

TEST(SurfaceIo, MissingGridIndexIsAnError) {
  testing::TempDir dir;
  PointCloud c;
  c.points = {Eigen::Vector3d(0, 0, 0)};
  WritePointCloudPly(dir.path() / "p.ply", c);
  EXPECT_THROW(ReadSurfacePly(dir.path() / "p.ply"), Error);
}

}  // namespace
}  // namespace fvg
