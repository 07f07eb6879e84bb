#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/io/dataset.h"
#include "fvg/io/image_io.h"
#include "fvg_test.h"

namespace fvg {
namespace {
namespace fs = std::filesystem;

Dataset MakeDataset(const fs::path& root) {
  Dataset ds;
  ds.root = root;
  for (int i = 0; i < 2; ++i) {
    DatasetView v;
    v.name = "view_00" + std::to_string(i);
    v.image = "images/" + v.name + ".png";
    v.mask = "masks/" + v.name + ".png";
    v.camera.width = 64;
    v.camera.height = 48;
    v.camera.fx = v.camera.fy = 80;
    v.camera.cx = 31.5;
    v.camera.cy = 23.5;
    v.camera.distortion = {0.01, 0, 0, 0, 0};
    v.cam_from_world = LookAt({0.3 * (i + 1), 0, 0.3}, {0, 0, 0});
    v.cam_from_world_true = LookAt({0.3 * (i + 1), 0.001, 0.3}, {0, 0, 0});
    ds.views.push_back(v);
    cv::Mat img(48, 64, CV_8UC3, cv::Scalar(10, 20, 30));
    cv::Mat mask = cv::Mat::zeros(48, 64, CV_8UC1);
    cv::circle(mask, {32, 24}, 10, 255, -1);
    WriteImageAtomic(root / v.image, img);
    WriteImageAtomic(root / v.mask, mask);
  }
  ds.extra["source"] = {{"format", "test"}};
  return ds;
}

TEST(Dataset, WriteReadRoundTrip) {
  testing::TempDir tmp;
  const Dataset ds = MakeDataset(tmp.path());
  WriteDatasetJson(ds);
  const Dataset back = ReadDataset(tmp.path());
  ASSERT_EQ(back.views.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back.views[i].name, ds.views[i].name);
    EXPECT_EQ(back.views[i].camera.fx, 80);
    EXPECT_EQ(back.views[i].camera.distortion.size(), 5u);
    EXPECT_LT(back.views[i].cam_from_world.rotation.angularDistance(ds.views[i].cam_from_world.rotation), 1e-15);
    EXPECT_LT((back.views[i].cam_from_world.translation - ds.views[i].cam_from_world.translation).norm(), 1e-15);
    ASSERT_TRUE(back.views[i].cam_from_world_true.has_value());
    const cv::Mat m = ReadViewMask(back, i);
    EXPECT_EQ(m.at<uchar>(24, 32), 255);
    EXPECT_EQ(m.at<uchar>(0, 0), 0);
  }
  EXPECT_EQ(back.extra["source"]["format"], "test");
}

void ExpectReadError(const fs::path& dir, const std::string& needle) {
  try {
    ReadDataset(dir);
    ADD_FAILURE() << "no error for " << needle;
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(needle), std::string::npos) << msg;
    EXPECT_NE(msg.find("dataset.json"), std::string::npos) << msg;
  }
}

TEST(Dataset, RejectsBadInputNamingTheFile) {
  testing::TempDir tmp;
  Dataset ds = MakeDataset(tmp.path());
  Json j = DatasetToJson(ds);
  const auto write = [&](const Json& doc) { WriteFileAtomic(tmp.path() / "dataset.json", doc.dump()); };

  Json nan_pose = j;
  nan_pose["views"][1]["cam_from_world"]["translation"][0] = nullptr;  // NaN is written as null
  write(nan_pose);
  ExpectReadError(tmp.path(), "views[1]");

  Json not_rotation = j;
  not_rotation["views"][0]["cam_from_world"]["rotation_wxyz"] = {0.5, 0.5, 0.5, 0.0};
  write(not_rotation);
  ExpectReadError(tmp.path(), "not a rotation");

  Json zero_focal = j;
  zero_focal["views"][0]["camera"]["fx"] = 0;
  write(zero_focal);
  ExpectReadError(tmp.path(), "focal");

  Json missing_image = j;
  missing_image["views"][0]["image"] = "images/nope.png";
  write(missing_image);
  ExpectReadError(tmp.path(), "image not found");

  Json duplicate = j;
  duplicate["views"][1]["name"] = duplicate["views"][0]["name"];
  write(duplicate);
  ExpectReadError(tmp.path(), "duplicate");

  Json wrong_format = j;
  wrong_format["format"] = "other";
  write(wrong_format);
  ExpectReadError(tmp.path(), "format");

  EXPECT_THROW(ReadDataset(tmp.path() / "absent"), Error);
}

TEST(Dataset, NamesAndPathsStayInsideTheFolder) {
  testing::TempDir tmp;
  const fs::path root = tmp.path() / "a" / "ds";
  Dataset ds = MakeDataset(root);
  WriteImageAtomic(tmp.path() / "a" / "outside.png", cv::Mat::zeros(48, 64, CV_8UC3));
  const Json j = DatasetToJson(ds);
  const auto write = [&](const Json& doc) { WriteFileAtomic(root / "dataset.json", doc.dump()); };
  for (const std::string& name : std::vector<std::string>{"../../../x", "a/b", "..", ".", "a\\b", "tab\there"}) {
    Json bad = j;
    bad["views"][1]["name"] = name;
    write(bad);
    ExpectReadError(root, "view name '" + name + "'");
  }
  const std::pair<std::string, std::string> paths[] = {
      {"../outside.png", "climbs out with '..'"},
      {"images/../../outside.png", "climbs out with '..'"},
      {(tmp.path() / "a" / "outside.png").string(), "is absolute"}};
  for (const auto& [path, why] : paths) {
    for (const char* key : {"image", "mask"}) {
      Json bad = j;
      bad["views"][0][key] = path;
      write(bad);
      ExpectReadError(root, why);
    }
    Json bad = j;
    bad["ground_truth"] = {{"mesh", path}};
    write(bad);
    ExpectReadError(root, why);
  }
  // Writing refuses them as well.
  ds.views[0].name = "../x";
  EXPECT_THROW(WriteDatasetJson(ds), Error);
  ds = MakeDataset(root);
  ds.views[0].image = "../outside.png";
  EXPECT_THROW(WriteDatasetJson(ds), Error);
}

TEST(Dataset, OnlyRegularFilesAndBoundedNumbers) {
  testing::TempDir tmp;
  Dataset ds = MakeDataset(tmp.path());
  Json j = DatasetToJson(ds);
  const auto write = [&](const Json& doc) { WriteFileAtomic(tmp.path() / "dataset.json", doc.dump()); };
  // An image that is a folder, or a link to a device, is refused when the dataset is read.
  fs::create_directories(tmp.path() / "images" / "dir.png");
  Json folder = j;
  folder["views"][0]["image"] = "images/dir.png";
  write(folder);
  ExpectReadError(tmp.path(), "is a folder");
  fs::create_symlink("/dev/zero", tmp.path() / "images" / "zero.png");
  Json device = j;
  device["views"][0]["image"] = "images/zero.png";
  write(device);
  ExpectReadError(tmp.path(), "not a regular file");
  // A number beyond double range names the file (nlohmann's out_of_range, not a parse error).
  WriteFileAtomic(tmp.path() / "dataset.json", "{\"format\": \"fvg-dataset\", \"version\": 1e999}");
  ExpectReadError(tmp.path(), "number overflow");
  // A camera focal length beyond 1e4 x the image side (fx = 1e18 looped the reconstruction).
  Json far_focal = j;
  far_focal["views"][0]["camera"]["fx"] = 1e18;
  write(far_focal);
  ExpectReadError(tmp.path(), "focal lengths");
  Json huge_size = j;
  huge_size["views"][0]["camera"]["width"] = 1e300;
  write(huge_size);
  ExpectReadError(tmp.path(), "width and height must lie in");
  Json far_camera = j;
  far_camera["views"][0]["cam_from_world"]["translation"] = {0, 0, 1e12};
  write(far_camera);
  ExpectReadError(tmp.path(), "translation is beyond");
}

TEST(Dataset, MaskOfAnotherSizeIsAnError) {
  testing::TempDir tmp;
  Dataset ds = MakeDataset(tmp.path());
  WriteImageAtomic(tmp.path() / ds.views[0].mask, cv::Mat::zeros(10, 10, CV_8UC1));
  WriteDatasetJson(ds);
  const Dataset back = ReadDataset(tmp.path());
  try {
    ReadViewMask(back, 0);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("10x10"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace fvg
