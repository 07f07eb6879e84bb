#include "fvg/recon/center.h"

#include <gtest/gtest.h>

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
