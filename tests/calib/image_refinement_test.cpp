// The image pipeline (SIFT, matching, tracks, bundle adjustment) on a textured table rendered
// exactly by plane homographies, and the image-level failure cases.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "fvg/calib/pose_refinement.h"
#include "fvg/core/error.h"
#include "fvg/io/image_io.h"
#include "fvg_test.h"
#include "synthetic_scene.h"
#include "textured_plane.h"

namespace fvg {
namespace {

using testing::PerturbCameras;
using testing::PosesOf;
using testing::StationCameras;

std::vector<Camera> TableCameras() {
  return StationCameras(DefaultIntrinsics(320, 240, 300), 4, 4, 25, 45, 0.4, Eigen::Vector3d::Zero());
}

TEST(RefinePoses, TexturedTableImagesRecoverRelativePoses) {
  const auto truth = TableCameras();
  const cv::Mat texture = testing::BlobTexture(3, 5.0);
  std::vector<cv::Mat> images;
  for (const Camera& c : truth) images.push_back(testing::RenderTexturedPlane(texture, c));
  const auto given = PerturbCameras(truth, 1.0, 0.005, 0.5, 0.0025, 31);

  PoseRefinementOptions options;
  options.features.max_features_per_view = 1200;  // enough here, and fast
  const PoseRefinementResult result = RefinePoses(given, images, {}, options);
  ASSERT_EQ(result.summary.status, PoseRefinementStatus::kRefined) << result.summary.message;
  EXPECT_TRUE(result.summary.table_constraint_used);
  const PoseComparison before = ComparePoses(PosesOf(given), PosesOf(truth));
  const PoseComparison after = ComparePoses(result.cam_from_world, PosesOf(truth));
  testing::ExpectRelativeErrorsShrink(before, after, 5);
  EXPECT_LT(after.similarity_offset.tilt_deg(), 0.1);
  EXPECT_LT(std::abs(after.similarity_offset.height_m()), 0.001);
}

TEST(RefinePoses, ImagesWithoutTextureKeepInputAndSaySo) {
  const auto truth = TableCameras();
  const auto given = PerturbCameras(truth, 1.0, 0.005, 0.0, 0.0, 32);
  std::vector<cv::Mat> images(truth.size(), cv::Mat(240, 320, CV_8UC1, cv::Scalar(128)));
  const PoseRefinementResult result = RefinePoses(given, images, {}, PoseRefinementOptions{});
  EXPECT_EQ(result.summary.status, PoseRefinementStatus::kKeptTooFewFeatures);
  EXPECT_NE(result.summary.message.find("too few features"), std::string::npos) << result.summary.message;
  for (std::size_t i = 0; i < given.size(); ++i) {
    EXPECT_EQ(result.cam_from_world[i].rotation.coeffs(), given[i].cam_from_world.rotation.coeffs());
    EXPECT_EQ(result.cam_from_world[i].translation, given[i].cam_from_world.translation);
  }
}

TEST(RefinePoses, WrongImageCountOrSizeIsAnError) {
  const auto truth = TableCameras();
  std::vector<cv::Mat> images(truth.size() - 1, cv::Mat(240, 320, CV_8UC1, cv::Scalar(128)));
  EXPECT_THROW(RefinePoses(truth, images, {}, PoseRefinementOptions{}), Error);
  images.push_back(cv::Mat(100, 100, CV_8UC1, cv::Scalar(128)));
  EXPECT_THROW(RefinePoses(truth, images, {}, PoseRefinementOptions{}), Error);
  images.back() = cv::Mat();
  EXPECT_THROW(RefinePoses(truth, images, {}, PoseRefinementOptions{}), Error);
}

TEST(RefineDatasetPoses, ViewWithoutImageIsAnErrorNamingIt) {
  testing::TempDir dir;
  const auto truth = TableCameras();
  Dataset dataset;
  dataset.root = dir.path();
  std::filesystem::create_directories(dir.path() / "images");
  const cv::Mat grey(240, 320, CV_8UC1, cv::Scalar(100));
  for (std::size_t i = 0; i < truth.size(); ++i) {
    DatasetView view;
    view.name = "view_" + std::to_string(i);
    view.image = "images/" + view.name + ".png";
    view.camera = truth[i].intrinsics;
    view.cam_from_world = truth[i].cam_from_world;
    if (i != 4) cv::imwrite((dir.path() / view.image).string(), grey);  // view_4: file missing
    dataset.views.push_back(view);
  }
  try {
    RefineDatasetPoses(dataset, PoseRefinementOptions{});
    FAIL() << "expected fvg::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("view_4"), std::string::npos) << e.what();
  }
  dataset.views[4].image.clear();  // no image at all
  try {
    RefineDatasetPoses(dataset, PoseRefinementOptions{});
    FAIL() << "expected fvg::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no image"), std::string::npos) << e.what();
  }
  // A NaN pose in the dataset structure.
  cv::imwrite((dir.path() / "images/view_4.png").string(), grey);
  dataset.views[4].image = "images/view_4.png";
  dataset.views[2].cam_from_world.rotation.w() = std::nan("");
  EXPECT_THROW(RefineDatasetPoses(dataset, PoseRefinementOptions{}), Error);
}

}  // namespace
}  // namespace fvg
