// Detection and centring in simulation: the servo loop converges from several start poses onto
// the object's axis (truth: the analytic shapes' centres) and fails clearly when nothing is in view.
#include <gtest/gtest.h>

#include "fvg/core/error.h"
#include "fvg/pipeline/centering.h"
#include "fvg/sim/objects.h"
#include "fvg/sim/render_dataset.h"
#include "fvg/sim/renderer.h"
#include "fvg_test.h"

namespace fvg {
namespace {

Renderer MakeRenderer(const std::string& object) {
  Scene scene;
  scene.object = MakeObject(object, {});
  return Renderer(std::move(scene));
}

ImageSource SourceOf(const Renderer& renderer) {
  return [&renderer](const Camera& camera) {
    RenderOptions options;
    options.threads = 1;
    return renderer.RenderView(camera, options).image;
  };
}

const CameraIntrinsics kSmall = DefaultIntrinsics(160, 120, 200.0);

struct StartPose {
  double x, y;
};

class CenteringFromStart : public ::testing::TestWithParam<StartPose> {};

TEST_P(CenteringFromStart, SphereConvergesOntoItsAxis) {
  static const Renderer renderer = MakeRenderer("sphere");  // radius 0.05, centre (0, 0, 0.05)
  const StartPose start = GetParam();
  const Camera initial = DownLookingCamera(kSmall, Eigen::Vector3d(start.x, start.y, 0.45));
  CenteringOptions options;
  const CenteringResult result = CenterOnObject(SourceOf(renderer), initial, options);
  ASSERT_TRUE(result.Converged()) << result.message;
  // Every iteration is recorded, from the start pose on.
  ASSERT_GE(result.iterations.size(), 1u);
  EXPECT_NEAR(result.iterations.front().camera_center.x(), start.x, 1e-12);
  EXPECT_NEAR(result.iterations.front().camera_center.y(), start.y, 1e-12);
  EXPECT_LE(result.iterations.back().error_norm_px, options.tolerance_px);
  // The camera moved parallel to the table only.
  for (const auto& it : result.iterations) EXPECT_NEAR(it.camera_center.z(), 0.45, 1e-12);
  // Directly above a sphere its silhouette is a circle centred on the principal point: the
  // final camera is above the sphere's centre (0.5 px at 0.4 m depth and f = 200 is 1 mm).
  const Eigen::Vector3d c = result.final_camera.Center();
  EXPECT_NEAR(c.x(), 0.0, 2e-3);
  EXPECT_NEAR(c.y(), 0.0, 2e-3);
  // Rough centre from the centring and probe images: near the true centre.
  EXPECT_NEAR(result.rough_center.x(), 0.0, 3e-3);
  EXPECT_NEAR(result.rough_center.y(), 0.0, 3e-3);
  EXPECT_NEAR(result.rough_center.z(), 0.05, 0.015);
  EXPECT_NEAR(result.rough_radius, 0.05, 0.02);
  // Far from the axis the error must shrink by the end (servo, not a random walk).
  if (result.iterations.size() > 1) {
    EXPECT_LT(result.iterations.back().error_norm_px, result.iterations.front().error_norm_px);
  }
}

INSTANTIATE_TEST_SUITE_P(StartPoses, CenteringFromStart,
                         ::testing::Values(StartPose{0.05, -0.04}, StartPose{-0.08, 0.03},
                                           StartPose{0.0, 0.0}, StartPose{0.02, 0.09},
                                           StartPose{-0.1, -0.07}));

TEST(Centering, SmoothPrismConvergesAboveItsAxis) {
  const Renderer renderer = MakeRenderer("smooth-prism");  // square 8 cm, axis through (0, 0)
  const Camera initial = DownLookingCamera(kSmall, Eigen::Vector3d(0.06, 0.05, 0.45));
  const CenteringResult result = CenterOnObject(SourceOf(renderer), initial);
  ASSERT_TRUE(result.Converged()) << result.message;
  // The prism is symmetric about x = 0 and y = 0: centred means above its axis.
  EXPECT_NEAR(result.final_camera.Center().x(), 0.0, 2e-3);
  EXPECT_NEAR(result.final_camera.Center().y(), 0.0, 2e-3);
  // The rough centre lies inside the prism (height 0.12).
  EXPECT_GT(result.rough_center.z(), 0.0);
  EXPECT_LT(result.rough_center.z(), 0.12);
}

TEST(Centering, NothingInViewIsAClearError) {
  const Renderer renderer = MakeRenderer("sphere");
  // 0.6 m away from the object: the image shows only the table.
  const Camera initial = DownLookingCamera(kSmall, Eigen::Vector3d(0.6, 0.6, 0.45));
  const CenteringResult result = CenterOnObject(SourceOf(renderer), initial);
  EXPECT_EQ(result.status, CenteringStatus::kNotInView);
  EXPECT_NE(result.message.find("not in view"), std::string::npos) << result.message;
  EXPECT_TRUE(result.iterations.empty());
  try {
    ThrowIfFailed(result);
    FAIL() << "ThrowIfFailed did not throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not in view"), std::string::npos) << e.what();
  }
}

TEST(Centering, TooFewIterationsIsAClearError) {
  const Renderer renderer = MakeRenderer("sphere");
  const Camera initial = DownLookingCamera(kSmall, Eigen::Vector3d(0.07, -0.05, 0.45));
  CenteringOptions options;
  options.max_iterations = 1;
  const CenteringResult result = CenterOnObject(SourceOf(renderer), initial, options);
  EXPECT_EQ(result.status, CenteringStatus::kNotConverged);
  EXPECT_NE(result.message.find("did not converge"), std::string::npos) << result.message;
  EXPECT_EQ(result.iterations.size(), 1u);
  EXPECT_THROW(ThrowIfFailed(result), Error);
}

TEST(Centering, RejectsACameraThatDoesNotLookDown) {
  const Renderer renderer = MakeRenderer("sphere");
  Camera tilted = DownLookingCamera(kSmall, Eigen::Vector3d(0, 0, 0.45));
  tilted.cam_from_world = LookAt(Eigen::Vector3d(0.2, 0, 0.45), Eigen::Vector3d(0, 0, 0));
  EXPECT_THROW(CenterOnObject(SourceOf(renderer), tilted), Error);
}

}  // namespace
}  // namespace fvg
