#include "fvg/recon/surface_io.h"

#include <gtest/gtest.h>

#include <cmath>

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
    if (s.states[i] == PointState::kFixed) { EXPECT_LT((back->positions[i] - s.positions[i]).norm(), 1e-6); }
  }
}

// Every grid point fixed on a sphere of radius r (or a bumpy star-shaped surface) around c.
SurfaceSnapshot FixedSnapshot(int n, const Eigen::Vector3d& center, double radius, double bump = 0.0) {
  SurfaceSnapshot s;
  s.topology = MakeSharedCubeSphereTopology(n);
  s.center = center;
  for (const auto& d : s.topology->directions) {
    const double r = radius * (1.0 + bump * std::sin(5 * d.x()) * std::cos(3 * d.y()) * d.z());
    s.positions.push_back(center + r * d);
    s.states.push_back(PointState::kFixed);
  }
  return s;
}

TEST(SurfaceMesh, AllFixedGivesAClosedGenusZeroMeshFacingOutward) {
  const Eigen::Vector3d c(0.1, -0.2, 0.3);
  for (const int n : {2, 3, 5, 8, 20}) {
    const SurfaceSnapshot s = FixedSnapshot(n, c, 0.05, n == 8 ? 0.3 : 0.0);
    SurfaceMeshSummary summary;
    std::vector<int> grid_index;
    const TriangleMesh mesh = SnapshotToMesh(s, &summary, &grid_index);
    const std::size_t quads = 6 * (n - 1) * (n - 1) + 12 * (n - 1);
    EXPECT_EQ(mesh.vertices.size(), static_cast<std::size_t>(6 * n * n)) << n;
    EXPECT_EQ(mesh.faces.size(), 2 * quads + 8) << n;
    EXPECT_TRUE(mesh.IsClosed()) << n;
    EXPECT_TRUE(summary.closed) << n;
    EXPECT_EQ(summary.holes, 0u) << n;
    EXPECT_EQ(summary.boundary_edges, 0u) << n;
    // Euler characteristic 2: V - E + F with E = 3F / 2 for a closed triangle mesh.
    const long v = static_cast<long>(mesh.vertices.size()), f = static_cast<long>(mesh.faces.size());
    EXPECT_EQ(v - 3 * f / 2 + f, 2) << n;
    ASSERT_EQ(grid_index.size(), mesh.vertices.size());
    for (std::size_t k = 0; k < grid_index.size(); ++k) EXPECT_EQ(mesh.vertices[k], s.positions[grid_index[k]]);
    // Every triangle faces away from the centre (the surface is star-shaped around it).
    for (const auto& t : mesh.faces) {
      const Eigen::Vector3d& a = mesh.vertices[t[0]];
      const Eigen::Vector3d normal = (mesh.vertices[t[1]] - a).cross(mesh.vertices[t[2]] - a);
      EXPECT_GT(normal.dot((a + mesh.vertices[t[1]] + mesh.vertices[t[2]]) / 3.0 - c), 0.0) << n;
    }
    if (n == 20) {
      // Inscribed polyhedron of a sphere: its volume approaches 4/3 pi r^3 from below.
      const double sphere = 4.0 / 3.0 * M_PI * std::pow(0.05, 3);
      EXPECT_LT(mesh.SignedVolume(), sphere);
      EXPECT_GT(mesh.SignedVolume(), 0.99 * sphere);
    }
  }
}

TEST(SurfaceMesh, LostPointsLeaveCountedHoles) {
  const int n = 9;
  SurfaceSnapshot s = FixedSnapshot(n, Eigen::Vector3d::Zero(), 0.05);
  // One point inside face 0 lost: its four quads keep the triangle of their other three points,
  // so the hole is the square of its four edge neighbours.
  s.states[CubeSphereIndex({0, 4, 4}, n)] = PointState::kLost;
  SurfaceMeshSummary one;
  const TriangleMesh mesh = SnapshotToMesh(s, &one);
  EXPECT_FALSE(one.closed);
  EXPECT_FALSE(mesh.IsClosed());
  EXPECT_EQ(one.holes, 1u);
  EXPECT_EQ(one.boundary_edges, 4u);
  EXPECT_EQ(one.points_not_fixed, 1u);
  EXPECT_EQ(one.vertices, static_cast<std::size_t>(6 * n * n - 1));
  // A second one on the opposite face: two holes.
  s.states[CubeSphereIndex({1, 2, 6}, n)] = PointState::kLost;
  SurfaceMeshSummary two;
  SnapshotToMesh(s, &two);
  EXPECT_EQ(two.holes, 2u);
  EXPECT_EQ(two.boundary_edges, 8u);
  // A lost block of 3 x 3 points: one larger hole.
  SurfaceSnapshot block = FixedSnapshot(n, Eigen::Vector3d::Zero(), 0.05);
  for (int r = 3; r <= 5; ++r)
    for (int col = 3; col <= 5; ++col) block.states[CubeSphereIndex({4, r, col}, n)] = PointState::kLost;
  SurfaceMeshSummary big;
  SnapshotToMesh(block, &big);
  EXPECT_EQ(big.holes, 1u);
  EXPECT_EQ(big.points_not_fixed, 9u);
  EXPECT_EQ(big.boundary_edges, 12u);
}

TEST(SurfaceMesh, WritesAPlyThatReadsBackAsTheSameMesh) {
  testing::TempDir dir;
  const SurfaceSnapshot s = FixedSnapshot(6, Eigen::Vector3d(0, 0, 0.05), 0.04);
  const SurfaceMeshSummary summary = WriteSurfaceMeshPly(dir.path() / "surface_mesh.ply", s);
  EXPECT_TRUE(summary.closed);
  const TriangleMesh back = ReadMesh(dir.path() / "surface_mesh.ply");
  EXPECT_EQ(back.faces.size(), summary.faces);
  EXPECT_TRUE(back.IsClosed());
  EXPECT_NEAR(back.SignedVolume(), SnapshotToMesh(s).SignedVolume(), 1e-12);
}

TEST(SurfaceMesh, SnapshotWithoutGridIsAnError) {
  SurfaceSnapshot s;
  s.positions = {Eigen::Vector3d::Zero()};
  s.states = {PointState::kFixed};
  EXPECT_THROW(SnapshotToMesh(s), Error);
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
