#include "fvg/recon/center.h"

#include <gtest/gtest.h>

#include <cmath>

#include "analytic_scene.h"
#include "fvg/core/error.h"
#include "scene_fixture.h"

namespace fvg {
namespace {

TEST(Center, TriangulatesExactRaysToTheirCommonPoint) {
  const auto cams = testing::PaperStations(Eigen::Vector3d(0, 0, 0.05), 0.5, 320, 240, 400);
  const Eigen::Vector3d x(0.012, -0.007, 0.061);
  std::vector<Eigen::Vector2d> pixels;
  for (const auto& c : cams) pixels.push_back(*c.ProjectWorld(x));
  double rms = -1;
  const Eigen::Vector3d got = TriangulateCentroidRays(cams, pixels, &rms);
  EXPECT_LT((got - x).norm(), 1e-9);
  EXPECT_LT(rms, 1e-9);
}

TEST(Center, LeastSquaresOfNoisyRays) {
  const auto cams = testing::PaperStations(Eigen::Vector3d(0, 0, 0.05), 0.5, 320, 240, 400);
  const Eigen::Vector3d x(0.0, 0.01, 0.05);
  std::vector<Eigen::Vector2d> pixels;
  int k = 0;
  for (const auto& c : cams) pixels.push_back(*c.ProjectWorld(x) + Eigen::Vector2d((k++ % 2) ? 1.0 : -1.0, 0.5));
  // One pixel of noise at 0.5 m with f = 400 moves each ray by ~1.25 mm.
  EXPECT_LT((TriangulateCentroidRays(cams, pixels) - x).norm(), 2.5e-3);
}

TEST(Center, RejectsTooFewOrParallelRays) {
  const auto cams = testing::PaperStations(Eigen::Vector3d(0, 0, 0.05), 0.5, 320, 240, 400);
  EXPECT_THROW(TriangulateCentroidRays({cams[0]}, {Eigen::Vector2d(160, 120)}), Error);
  // The same camera twice through the same pixel: parallel rays.
  EXPECT_THROW(TriangulateCentroidRays({cams[0], cams[0]}, {Eigen::Vector2d(160, 120), Eigen::Vector2d(160, 120)}),
               Error);
}

TEST(BoundingSphere, ContainsTheObjectAndIsVerified) {
  const auto ball = testing::MakeSphere(Eigen::Vector3d(0.005, 0.0, 0.05), 0.05);
  const auto scene = testing::MakeScene(ball.AsHit(), Eigen::Vector3d(0, 0, 0.05));
  // The sphere must hold the object: centre distance + object radius <= rs.
  EXPECT_LE((scene.sphere.center - ball.center).norm() + 0.05, scene.sphere.radius);
  // Not absurdly large either (margin 15% plus cone slack).
  EXPECT_LT(scene.sphere.radius, 0.1);
  EXPECT_EQ(CountSpherePointsInsideHull(*scene.hull, scene.sphere.center, scene.sphere.radius, 20), 0);
}

// A sphere that has to grow: three views from nearly the same direction above a ball on a table,
// whose hull reaches down to the table, beyond the silhouettes' extent at the centre. The
// verified radius is the first of r0, 1.15 r0, 1.15^2 r0, ... (r0 the extent, no margin) whose
// sphere has no point inside the hull, counted on the same grid; with no growth allowed the error
// says how many points are inside.
TEST(BoundingSphere, GrowsToTheFirstRadiusWithNoPointInside) {
  const auto ball = testing::MakeSphere(Eigen::Vector3d(0, 0, 0.05), 0.03);
  std::vector<Camera> cams;
  for (const Eigen::Vector3d& eye : {Eigen::Vector3d(0.05, 0, 0.55), Eigen::Vector3d(-0.03, 0.04, 0.55),
                                     Eigen::Vector3d(-0.03, -0.04, 0.55)}) {
    Camera c;
    c.intrinsics = testing::PaperStations(Eigen::Vector3d(0, 0, 0.05), 0.5, 320, 240, 400).front().intrinsics;
    c.cam_from_world = LookAt(eye, Eigen::Vector3d(0, 0, 0.05));
    cams.push_back(c);
  }
  std::vector<cv::Mat> masks;
  std::vector<std::vector<Eigen::Vector2d>> contours;
  for (const auto& c : cams) {
    masks.push_back(testing::RasteriseMask(c, ball.AsHit()));
    contours.push_back(testing::MaskContour(masks.back()));
  }
  VisualHullTestOptions table;
  table.support_plane = Eigen::Vector4d(0, 0, 1, 0);  // z >= 0
  const VisualHullTest hull(cams, masks, table);
  const Eigen::Vector3d center = ball.center;
  ASSERT_TRUE(hull.Contains(center));
  BoundingSphereOptions o;
  o.margin = 0.0;
  o.verify_resolution = 16;
  const BoundingSphere s = EstimateBoundingSphere(hull, center, contours, o);
  ASSERT_GE(s.grow_steps, 2) << s.message;
  EXPECT_NEAR(s.radius, s.extent_radius * std::pow(o.grow_factor, s.grow_steps), 1e-12 * s.radius);
  EXPECT_EQ(CountSpherePointsInsideHull(hull, center, s.radius, o.verify_resolution), 0);
  for (int k = 0; k < s.grow_steps; ++k)
    EXPECT_GT(CountSpherePointsInsideHull(hull, center, s.extent_radius * std::pow(o.grow_factor, k), o.verify_resolution), 0)
        << "radius " << k;
  const int inside_first = CountSpherePointsInsideHull(hull, center, s.extent_radius, o.verify_resolution);
  o.max_grow_steps = 0;
  try {
    EstimateBoundingSphere(hull, center, contours, o);
    FAIL() << "expected fvg::Error";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find(std::to_string(inside_first) + " points of the sphere"), std::string::npos)
        << error.what();
  }
}

TEST(BoundingSphere, CameraInsideTheSphereIsAnError) {
  const auto ball = testing::MakeSphere(Eigen::Vector3d(0, 0, 0.05), 0.05);
  auto cams = testing::PaperStations(Eigen::Vector3d(0, 0, 0.05), 0.5, 160, 120, 200);
  // Move one camera very close to the object (5.5 cm from its centre, 5 mm from its surface):
  // any sphere holding the object with the margin holds the camera.
  cams[5].cam_from_world = LookAt(Eigen::Vector3d(0.055, 0, 0.05), Eigen::Vector3d(0, 0, 0.05));
  std::vector<cv::Mat> masks;
  std::vector<std::vector<Eigen::Vector2d>> contours;
  for (const auto& c : cams) {
    masks.push_back(testing::RasteriseMask(c, ball.AsHit()));
    contours.push_back(testing::MaskContour(masks.back()));
  }
  VisualHullTest hull(cams, masks);
  try {
    EstimateBoundingSphere(hull, ball.center, contours);
    FAIL() << "expected fvg::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("inside the sphere"), std::string::npos) << e.what();
  }
}

TEST(BoundingSphere, AllSilhouettesFullCannotBeVerified) {
  auto cams = testing::PaperStations(Eigen::Vector3d(0, 0, 0.05), 0.5, 80, 60, 100);
  std::vector<cv::Mat> masks;
  std::vector<std::vector<Eigen::Vector2d>> contours;
  for (std::size_t k = 0; k < cams.size(); ++k) {
    masks.emplace_back(60, 80, CV_8UC1, cv::Scalar(255));
    contours.push_back(testing::MaskContour(masks.back()));
  }
  VisualHullTest hull(cams, masks);
  BoundingSphereOptions o;
  o.verify_resolution = 6;
  EXPECT_THROW(EstimateBoundingSphere(hull, Eigen::Vector3d(0, 0, 0.05), contours, o), Error);
}

}  // namespace
}  // namespace fvg
