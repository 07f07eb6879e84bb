// Built-in shapes against closed-form volumes, closedness and placement on the table.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "fvg/sim/objects.h"
#include "fvg_test.h"

namespace fvg {
namespace {

TEST(Objects, SphereIsClosedWithAnalyticVolume) {
  const double r = 0.05;
  const TriangleMesh mesh = MakeSphereMesh(r, 128);
  EXPECT_TRUE(mesh.IsClosed());
  const double truth = 4.0 / 3.0 * std::numbers::pi * r * r * r;
  // Inscribed polyhedron: slightly smaller, by O(1/n^2) (about 0.1% at 128 segments).
  EXPECT_LT(mesh.SignedVolume(), truth);
  EXPECT_NEAR(mesh.SignedVolume(), truth, 0.003 * truth);
  EXPECT_NEAR(mesh.SurfaceArea(), 4 * std::numbers::pi * r * r, 0.003 * 4 * std::numbers::pi * r * r);
  for (const auto& v : mesh.vertices) EXPECT_NEAR(v.norm(), r, 1e-12);
}

TEST(Objects, Sphere16kTriangles) {
  // The benchmark's "16k-triangle sphere" is resolution 128.
  const TriangleMesh mesh = MakeSphereMesh(0.05, 128);
  EXPECT_GT(mesh.faces.size(), 16000u);
  EXPECT_LT(mesh.faces.size(), 16500u);
}

TEST(Objects, CylinderVolume) {
  const double r = 0.04, h = 0.12;
  const TriangleMesh mesh = MakeCylinderMesh(r, h, 128);
  EXPECT_TRUE(mesh.IsClosed());
  const double truth = std::numbers::pi * r * r * h;
  EXPECT_NEAR(mesh.SignedVolume(), truth, 0.001 * truth);
  EXPECT_NEAR(mesh.BoundingMin().z(), 0.0, 1e-15);
  EXPECT_NEAR(mesh.BoundingMax().z(), h, 1e-15);
}

TEST(Objects, TorusVolume) {
  const double major = 0.05, minor = 0.02;
  const TriangleMesh mesh = MakeTorusMesh(major, minor, 128, 64);
  EXPECT_TRUE(mesh.IsClosed());
  const double truth = 2 * std::numbers::pi * std::numbers::pi * major * minor * minor;
  EXPECT_NEAR(mesh.SignedVolume(), truth, 0.003 * truth);
}

TEST(Objects, EllipsoidVolume) {
  const TriangleMesh mesh = MakeEllipsoidMesh({0.06, 0.04, 0.05}, 128);
  EXPECT_TRUE(mesh.IsClosed());
  const double truth = 4.0 / 3.0 * std::numbers::pi * 0.06 * 0.04 * 0.05;
  EXPECT_NEAR(mesh.SignedVolume(), truth, 0.003 * truth);
}

TEST(Objects, SmoothPrismVolume) {
  const double half = 0.04, rc = 0.015, h = 0.12;
  const TriangleMesh mesh = MakeSmoothPrismMesh(half, rc, h, 32);
  EXPECT_TRUE(mesh.IsClosed());
  // Square minus the four corner squares plus four quarter discs.
  const double truth = ((2 * half) * (2 * half) - (4 - std::numbers::pi) * rc * rc) * h;
  EXPECT_NEAR(mesh.SignedVolume(), truth, 0.001 * truth);
  // Sharp corners: exactly the box.
  const TriangleMesh box = MakeSmoothPrismMesh(half, 0.0, h, 1);
  EXPECT_NEAR(box.SignedVolume(), 4 * half * half * h, 1e-15);
}

TEST(Objects, CubeVolume) {
  const TriangleMesh mesh = MakeBoxMesh({0.08, 0.08, 0.08});
  EXPECT_TRUE(mesh.IsClosed());
  EXPECT_NEAR(mesh.SignedVolume(), 0.08 * 0.08 * 0.08, 1e-15);
}

TEST(Objects, RevolutionOfAConeMatchesFormula) {
  // Cone of radius r and height h: profile (0,0) (r,0) (0,h).
  const double r = 0.03, h = 0.1;
  const TriangleMesh mesh = MakeRevolutionMesh({{0, 0}, {r, 0}, {0, h}}, 256);
  EXPECT_TRUE(mesh.IsClosed());
  const double truth = std::numbers::pi * r * r * h / 3.0;
  EXPECT_NEAR(mesh.SignedVolume(), truth, 0.001 * truth);
}

TEST(Objects, EveryBuiltinIsClosedAndRestsOnTheTable) {
  ObjectOptions options;
  options.resolution = 48;
  for (const std::string& name : BuiltinObjectNames()) {
    SCOPED_TRACE(name);
    const TriangleMesh mesh = MakeObject(name, options);
    EXPECT_TRUE(mesh.IsClosed());
    EXPECT_GT(mesh.SignedVolume(), 0.0);  // outward orientation
    EXPECT_NEAR(mesh.BoundingMin().z(), 0.0, 1e-12);
    const Eigen::Vector3d size = mesh.BoundingMax() - mesh.BoundingMin();
    EXPECT_GT(size.maxCoeff(), 0.07);  // about 10-20 cm objects
    EXPECT_LT(size.maxCoeff(), 0.25);
    const Eigen::Vector3d mid = 0.5 * (mesh.BoundingMax() + mesh.BoundingMin());
    EXPECT_NEAR(mid.x(), 0.0, 1e-12);
    EXPECT_NEAR(mid.y(), 0.0, 1e-12);
  }
}

TEST(Objects, BottleDimensions) {
  const TriangleMesh mesh = MakeObject("bottle", {});
  EXPECT_NEAR(mesh.BoundingMax().z(), 0.20, 1e-12);
  EXPECT_NEAR(mesh.BoundingMax().x(), 0.035, 1e-12);
}

TEST(Objects, PlacementScaleYawOffset) {
  ObjectOptions options;
  options.resolution = 64;
  options.scale = 2.0;
  options.yaw_deg = 90.0;
  options.offset_xy = {0.1, -0.2};
  const TriangleMesh mesh = MakeObject("ellipsoid", options);
  const Eigen::Vector3d lo = mesh.BoundingMin(), hi = mesh.BoundingMax();
  // Semi-axes (0.06, 0.04, 0.05) scaled by 2, turned by 90 deg: x and y extents swap.
  EXPECT_NEAR(hi.x() - lo.x(), 2 * 2 * 0.04, 1e-9);
  EXPECT_NEAR(hi.y() - lo.y(), 2 * 2 * 0.06, 1e-3);  // UV vertices reach y extremes closely
  EXPECT_NEAR(hi.z() - lo.z(), 2 * 2 * 0.05, 1e-12);
  EXPECT_NEAR(0.5 * (lo.x() + hi.x()), 0.1, 1e-9);
  EXPECT_NEAR(0.5 * (lo.y() + hi.y()), -0.2, 1e-9);
  EXPECT_NEAR(lo.z(), 0.0, 1e-12);
}

TEST(Objects, UnknownNameFailsWithMessage) {
  try {
    MakeObject("no-such-shape", {});
    FAIL() << "expected fvg::Error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-shape"), std::string::npos);
  }
}

TEST(Objects, MeshFileRestsOnTable) {
  FVG_REQUIRE_SHARED("meshes/ycb/025_mug/mug_visual.obj");
  ObjectOptions options;
  options.offset_xy = {0.02, 0.03};
  const TriangleMesh mesh =
      MakeObject((testing::SharedDatasets() / "meshes/ycb/025_mug/mug_visual.obj").string(), options);
  EXPECT_GT(mesh.faces.size(), 1000u);
  EXPECT_NEAR(mesh.BoundingMin().z(), 0.0, 1e-12);
  const Eigen::Vector3d mid = 0.5 * (mesh.BoundingMax() + mesh.BoundingMin());
  EXPECT_NEAR(mid.x(), 0.02, 1e-9);
  EXPECT_NEAR(mid.y(), 0.03, 1e-9);
}

}  // namespace
}  // namespace fvg
