#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>

#include "fvg/core/camera.h"
#include "fvg/core/error.h"

namespace fvg {
namespace {

CameraIntrinsics MakeIntrinsics() {
  CameraIntrinsics c;
  c.width = 640;
  c.height = 480;
  c.fx = 800;
  c.fy = 810;
  c.cx = 319.5;
  c.cy = 239.5;
  return c;
}

TEST(Camera, ProjectsHandComputedPixel) {
  Camera cam{MakeIntrinsics(), Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 0.4))};
  // World (0.01, -0.02, 0.1) -> camera (0.01, -0.02, 0.5) -> (800*0.02+319.5, 810*-0.04+239.5).
  const auto px = cam.ProjectWorld({0.01, -0.02, 0.1});
  ASSERT_TRUE(px.has_value());
  EXPECT_NEAR(px->x(), 335.5, 1e-12);
  EXPECT_NEAR(px->y(), 207.1, 1e-12);
  EXPECT_NEAR(cam.Center().z(), -0.4, 1e-15);
  EXPECT_FALSE(cam.ProjectWorld({0, 0, -0.5}).has_value());  // behind the camera
  EXPECT_LT(cam.Depth({0, 0, -0.5}), 0);
}

TEST(Camera, DistortionMatchesOpenCvAndInvertsExactly) {
  CameraIntrinsics c = MakeIntrinsics();
  c.distortion = {-0.21, 0.08, 0.0012, -0.0007, -0.01};
  std::vector<cv::Point3d> object;
  for (double x = -0.3; x <= 0.3; x += 0.1)
    for (double y = -0.2; y <= 0.2; y += 0.1) object.emplace_back(x, y, 1.0);
  std::vector<cv::Point2d> expected;
  const cv::Mat K = (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
  cv::projectPoints(object, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, c.distortion, expected);
  for (std::size_t i = 0; i < object.size(); ++i) {
    const Eigen::Vector2d px = c.Project({object[i].x, object[i].y, object[i].z});
    EXPECT_NEAR(px.x(), expected[i].x, 1e-9);
    EXPECT_NEAR(px.y(), expected[i].y, 1e-9);
    const Eigen::Vector2d back = c.NormalizedFromImage(px);
    EXPECT_NEAR(back.x(), object[i].x, 1e-10);
    EXPECT_NEAR(back.y(), object[i].y, 1e-10);
  }
}

TEST(Camera, ViewingRayPassesThroughProjectedPoint) {
  CameraIntrinsics c = MakeIntrinsics();
  c.distortion = {0.05, -0.01, 0, 0};
  const Camera cam{c, LookAt({0.3, -0.2, 0.5}, {0, 0, 0.05})};
  const Eigen::Vector3d X(0.02, 0.01, 0.07);
  const Eigen::Vector2d px = *cam.ProjectWorld(X);
  const Ray ray = cam.ViewingRay(px);
  const Eigen::Vector3d to_x = X - ray.origin;
  EXPECT_LT((to_x - to_x.dot(ray.direction) * ray.direction).norm(), 1e-10);
  EXPECT_GT(to_x.dot(ray.direction), 0);
}

TEST(Camera, LookAtCentresTargetAndKeepsUpUp) {
  const Camera cam{MakeIntrinsics(), LookAt({0.4, 0, 0.3}, {0, 0, 0.05})};
  const Eigen::Vector2d px = *cam.ProjectWorld({0, 0, 0.05});
  EXPECT_NEAR(px.x(), 319.5, 1e-9);
  EXPECT_NEAR(px.y(), 239.5, 1e-9);
  // A point above the target appears higher in the image (smaller y).
  EXPECT_LT(cam.ProjectWorld({0, 0, 0.1})->y(), px.y());
  EXPECT_NEAR((cam.Center() - Eigen::Vector3d(0.4, 0, 0.3)).norm(), 0, 1e-12);
  // Top view: looking straight down is well defined.
  const Camera top{MakeIntrinsics(), LookAt({0, 0, 0.5}, {0, 0, 0})};
  EXPECT_NEAR(top.OpticalAxis().z(), -1, 1e-12);
  EXPECT_TRUE(top.cam_from_world.IsValid());
}

TEST(Camera, DecomposesProjectionMatrixOfAnySignAndScale) {
  Eigen::Matrix3d K;
  K << 3310.4, 1.5, 316.73, 0, 3325.5, 200.55, 0, 0, 1;
  const Rigid3d pose(Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, -0.5).normalized())),
                     Eigen::Vector3d(-0.01, -0.03, 0.67));
  for (double scale : {1.0, 2.5, -0.003}) {
    const Eigen::Matrix<double, 3, 4> P = scale * K * pose.Matrix3x4();
    Eigen::Matrix3d K_out;
    Rigid3d pose_out;
    DecomposeProjectionMatrix(P, &K_out, &pose_out);
    EXPECT_LT((K_out - K).cwiseAbs().maxCoeff(), 1e-6) << "scale " << scale;
    EXPECT_LT(pose_out.rotation.angularDistance(pose.rotation), 1e-12);
    EXPECT_LT((pose_out.translation - pose.translation).norm(), 1e-12);
  }
  Eigen::Matrix<double, 3, 4> singular = Eigen::Matrix<double, 3, 4>::Zero();
  Eigen::Matrix3d K_out;
  Rigid3d pose_out;
  EXPECT_THROW(DecomposeProjectionMatrix(singular, &K_out, &pose_out), Error);
}

TEST(Camera, RejectsInvalidIntrinsics) {
  std::string why;
  CameraIntrinsics c = MakeIntrinsics();
  EXPECT_TRUE(c.IsValid(&why));
  c.fx = 0;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("focal"), std::string::npos);
  c = MakeIntrinsics();
  c.cy = std::nan("");
  EXPECT_FALSE(c.IsValid(&why));
  c = MakeIntrinsics();
  c.distortion = {0.1, 0.2, 0.3};
  EXPECT_FALSE(c.IsValid(&why));
}

TEST(Camera, ScaledIntrinsicsProjectConsistently) {
  const CameraIntrinsics full = MakeIntrinsics();
  const CameraIntrinsics half = full.Scaled(0.5);
  EXPECT_EQ(half.width, 320);
  const Eigen::Vector3d p(0.03, -0.01, 0.5);
  const Eigen::Vector2d a = full.Project(p), b = half.Project(p);
  // Pixel-centre convention: (b + 0.5) = 0.5 (a + 0.5).
  EXPECT_NEAR(b.x() + 0.5, 0.5 * (a.x() + 0.5), 1e-12);
  EXPECT_NEAR(b.y() + 0.5, 0.5 * (a.y() + 0.5), 1e-12);
}

}  // namespace
}  // namespace fvg
