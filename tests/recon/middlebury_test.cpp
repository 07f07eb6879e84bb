// Real photographs: the Middlebury dino (16 views, black background). Cameras are parsed here
// directly from dinoSR_par.txt (P = K [R | t]), silhouettes by the dataset README's recipe.
#include <gtest/gtest.h>

#include <fstream>

#include "fvg/io/image_io.h"
#include "fvg/recon/sphere_compression.h"
#include "fvg/recon/sphere_setup.h"
#include "fvg/silhouette/silhouette.h"
#include "fvg_test.h"

namespace fvg {
namespace {

TEST(Middlebury, DinoReconstructsWithBothMethods) {
  FVG_REQUIRE_SHARED("images/middlebury_dinoSparseRing/dinoSR_par.txt");
  const auto dir = testing::SharedDatasets() / "images/middlebury_dinoSparseRing";
  std::ifstream in(dir / "dinoSR_par.txt");
  int n = 0;
  in >> n;
  ASSERT_EQ(n, 16);
  std::vector<Camera> cameras;
  std::vector<cv::Mat> masks;
  std::vector<std::string> names;
  SilhouetteOptions recipe;
  recipe.threshold_mode = ThresholdMode::kFixed;
  recipe.threshold = 0.19 * 255;
  recipe.dilate_iterations = 10;
  recipe.erode_iterations = 7;
  for (int i = 0; i < n; ++i) {
    std::string name;
    Eigen::Matrix3d K, R;
    Eigen::Vector3d t;
    in >> name;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) in >> K(r, c);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) in >> R(r, c);
    in >> t.x() >> t.y() >> t.z();
    ASSERT_TRUE(in.good());
    const cv::Mat image = ReadImage(dir / name);
    Camera cam;
    cam.intrinsics.width = image.cols;
    cam.intrinsics.height = image.rows;
    cam.intrinsics.fx = K(0, 0);
    cam.intrinsics.fy = K(1, 1);
    cam.intrinsics.cx = K(0, 2);
    cam.intrinsics.cy = K(1, 2);
    cam.cam_from_world = Rigid3d(R, t);
    cameras.push_back(cam);
    masks.push_back(ExtractSilhouette(image, recipe).mask);
    names.push_back(name);
  }
  const SphereSetup setup = PrepareSphereSetup(cameras, masks, names);
  // Upstream tight bounding box of the dinosaur: the centre lies inside it; the sphere is at
  // least as wide as the box's longest side and not absurdly larger than its diagonal.
  const Eigen::Vector3d lo(-0.061897, -0.018874, -0.057845), hi(0.010897, 0.068227, 0.015495);
  EXPECT_TRUE((setup.center.array() > lo.array()).all() && (setup.center.array() < hi.array()).all())
      << setup.center.transpose();
  EXPECT_GT(2 * setup.sphere.radius, (hi - lo).maxCoeff());
  EXPECT_LT(setup.sphere.radius, (hi - lo).norm());
  for (CompressionMode mode : {CompressionMode::kFast, CompressionMode::kPaper}) {
    SphereCompressionOptions o;
    o.mode = mode;
    o.grid_resolution = 12;
    SphereCompression sc(setup.hull, setup.center, setup.sphere.radius, o);
    const auto summary = sc.Run();
    EXPECT_EQ(summary.termination, CompressionTermination::kAllFixedOrLost) << ToString(mode);
    EXPECT_EQ(summary.points_lost, 0u) << ToString(mode);
    // Every fixed point lies in the hull or within the tolerance of it, and on the outline of
    // at least one view: inside or within 1.5 px in every view, |phi| < 2.5 px in one.
    for (const auto& p : sc.Positions()) {
      double worst = -1e9, best = 1e9;
      for (std::size_t v = 0; v < setup.hull->NumViews(); ++v) {
        double phi = 0;
        if (setup.hull->TestView(v, p, &phi) == ViewTest::kOutsideImage) continue;
        worst = std::max(worst, phi);
        best = std::min(best, std::abs(phi));
      }
      EXPECT_LT(worst, 1.5) << ToString(mode);
      EXPECT_LT(best, 2.5) << ToString(mode);
    }
  }
}

}  // namespace
}  // namespace fvg
