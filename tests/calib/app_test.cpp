// fvg-refine-poses end to end on a tiny dataset (skips when the app is not built).
#include <gtest/gtest.h>

#include <cstdlib>
#include <opencv2/imgcodecs.hpp>

#include "fvg/core/json.h"
#include "fvg/io/dataset.h"
#include "fvg_test.h"
#include "synthetic_scene.h"

namespace fvg {
namespace {

Dataset WriteUniformDataset(const std::filesystem::path& root) {
  const auto cameras = testing::StationCameras(DefaultIntrinsics(160, 120, 150), 4, 0);
  Dataset dataset;
  dataset.root = root;
  std::filesystem::create_directories(root / "images");
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    DatasetView view;
    view.name = "view_" + std::to_string(i);
    view.image = "images/" + view.name + ".png";
    view.camera = cameras[i].intrinsics;
    view.cam_from_world = cameras[i].cam_from_world;
    cv::imwrite((root / view.image).string(), cv::Mat(120, 160, CV_8UC1, cv::Scalar(90)));
    dataset.views.push_back(view);
  }
  WriteDatasetJson(dataset);
  return dataset;
}

int RunRefinePoses(const std::string& args) {
  const std::string command = (testing::BinDir() / "fvg-refine-poses").string() + " --quiet " + args + " 2>/dev/null";
  return std::system(command.c_str());
}

TEST(RefinePosesApp, UntexturedDatasetIsCopiedWithInputPosesAndStatus) {
  if (!std::filesystem::exists(testing::BinDir() / "fvg-refine-poses")) GTEST_SKIP() << "fvg-refine-poses not built";
  testing::TempDir dir;
  const Dataset input = WriteUniformDataset(dir.path() / "in");
  ASSERT_EQ(RunRefinePoses("--dataset " + (dir.path() / "in").string() + " --out " + (dir.path() / "out").string()), 0);
  const Dataset output = ReadDataset(dir.path() / "out");
  ASSERT_EQ(output.views.size(), input.views.size());
  for (std::size_t i = 0; i < input.views.size(); ++i) {
    EXPECT_TRUE(std::filesystem::exists(output.ImagePath(i)));
    EXPECT_LT(RotationAngle(output.views[i].cam_from_world.rotation, input.views[i].cam_from_world.rotation), 1e-12);
    EXPECT_LT((output.views[i].cam_from_world.translation - input.views[i].cam_from_world.translation).norm(), 1e-12);
  }
  const Json summary = ReadJsonFile(dir.path() / "out" / "summary.json");
  EXPECT_EQ(summary.at("status").get<std::string>(), "kept_input_too_few_features");
}

TEST(RefinePosesApp, MissingImageOrSameFolderFailsWithNonZeroExit) {
  if (!std::filesystem::exists(testing::BinDir() / "fvg-refine-poses")) GTEST_SKIP() << "fvg-refine-poses not built";
  testing::TempDir dir;
  WriteUniformDataset(dir.path() / "in");
  EXPECT_NE(RunRefinePoses("--dataset " + (dir.path() / "in").string() + " --out " + (dir.path() / "in").string()), 0);
  std::filesystem::remove(dir.path() / "in" / "images" / "view_2.png");
  EXPECT_NE(RunRefinePoses("--dataset " + (dir.path() / "in").string() + " --out " + (dir.path() / "out").string()), 0);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "out" / "dataset.json"));
}

}  // namespace
}  // namespace fvg
