// COLMAP binary models and nerfstudio-style transforms.json, written by the tests: a camera
// whose pixel projection is computed by hand, text and binary forms of one model giving the same
// dataset, per-frame intrinsics, distortion, mask_path, a folder as input, and every unsupported
// item an error that names the file (never silently dropped).
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "fvg/core/error.h"
#include "fvg/core/json.h"
#include "fvg/import/import.h"
#include "fvg/io/dataset.h"
#include "fvg/io/image_io.h"
#include "fvg_test.h"

namespace fvg {
namespace {

namespace fs = std::filesystem;
using fvg::testing::TempDir;

// Little-endian binary writer in COLMAP's layout.
class Bin {
 public:
  template <typename T>
  Bin& Put(T value) {
    char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    data_.append(bytes, sizeof(T));
    return *this;
  }
  Bin& Name(const std::string& s) {
    data_ += s;
    data_.push_back('\0');
    return *this;
  }
  void Write(const fs::path& path) const {
    fs::create_directories(path.parent_path());
    std::ofstream(path, std::ios::binary).write(data_.data(), static_cast<std::streamsize>(data_.size()));
  }
  std::string& data() { return data_; }

 private:
  std::string data_;
};

void WriteImage(const fs::path& path, int width, int height, int channels = 3) {
  fs::create_directories(path.parent_path());
  cv::Mat image(height, width, channels == 4 ? CV_8UC4 : CV_8UC3, cv::Scalar::all(30));
  cv::circle(image, cv::Point(width / 2, height / 2), height / 4, cv::Scalar::all(220), cv::FILLED);
  ASSERT_TRUE(cv::imwrite(path.string(), image));
}

// The importer's error message, or "(no error)" when it succeeds.
std::string ImportFailure(const ImportOptions& options) {
  try {
    ImportDataset(options);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

// One PINHOLE camera (id 7): fx 500, fy 510, principal point (320.5, 240) in COLMAP's corner
// origin; one OPENCV camera (id 3). Image 11 (PINHOLE) is rotated by 90 degrees about z:
// q = (cos 45, 0, 0, sin 45), t = (0.1, 0.2, 0.3); image 4 (OPENCV) identity, t = (0, 0, 2).
void WriteBinaryModel(const fs::path& model, int points_for_first = 2) {
  Bin cameras;
  cameras.Put<std::uint64_t>(2);
  cameras.Put<std::int32_t>(7).Put<std::int32_t>(1).Put<std::uint64_t>(640).Put<std::uint64_t>(480);
  for (double p : {500.0, 510.0, 320.5, 240.0}) cameras.Put(p);
  cameras.Put<std::int32_t>(3).Put<std::int32_t>(4).Put<std::uint64_t>(640).Put<std::uint64_t>(480);
  for (double p : {600.0, 600.0, 320.0, 240.0, -0.1, 0.01, 0.001, -0.002}) cameras.Put(p);
  cameras.Write(model / "cameras.bin");
  Bin images;
  images.Put<std::uint64_t>(2);
  const double h = std::sqrt(0.5);
  images.Put<std::int32_t>(11);
  for (double v : {h, 0.0, 0.0, h, 0.1, 0.2, 0.3}) images.Put(v);
  images.Put<std::int32_t>(7).Name("a.png").Put<std::uint64_t>(points_for_first);
  for (int k = 0; k < points_for_first; ++k) images.Put(12.5).Put(30.25).Put<std::int64_t>(k == 0 ? -1 : 42);
  images.Put<std::int32_t>(4);
  for (double v : {1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0}) images.Put(v);
  images.Put<std::int32_t>(3).Name("b.png").Put<std::uint64_t>(0);
  images.Write(model / "images.bin");
}

TEST(ImportColmapBinary, HandComputedCameraAndPixel) {
  TempDir tmp;
  const fs::path model = tmp.path() / "project" / "sparse" / "0";
  WriteBinaryModel(model);
  WriteImage(tmp.path() / "project" / "images" / "a.png", 640, 480);
  WriteImage(tmp.path() / "project" / "images" / "b.png", 640, 480);
  ImportOptions options;
  options.format = ImportFormat::kColmap;
  options.input = model;
  options.out_dir = tmp.path() / "out";
  options.progress = false;
  ASSERT_EQ(ImportDataset(options).views, 2);
  const Dataset d = ReadDataset(options.out_dir);
  ASSERT_EQ(d.views.size(), 2u);
  const DatasetView& a = d.views[0];
  EXPECT_EQ(a.name, "a");
  EXPECT_DOUBLE_EQ(a.camera.fx, 500.0);
  EXPECT_DOUBLE_EQ(a.camera.fy, 510.0);
  EXPECT_DOUBLE_EQ(a.camera.cx, 320.0);  // COLMAP corner origin minus 0.5
  EXPECT_DOUBLE_EQ(a.camera.cy, 239.5);
  // R = rotation by 90 degrees about z: x_cam = (-y, x, z) + t. The world point (0.5, 0, 1):
  // x_cam = (0.1, 0.7, 1.3), pixel = (500 * 0.1 / 1.3 + 320, 510 * 0.7 / 1.3 + 239.5).
  const Camera camera{a.camera, a.cam_from_world};
  const auto px = camera.ProjectWorld(Eigen::Vector3d(0.5, 0, 1));
  ASSERT_TRUE(px.has_value());
  EXPECT_NEAR(px->x(), 358.46153846153845, 1e-9);
  EXPECT_NEAR(px->y(), 514.1153846153846, 1e-9);
  // Camera centre -R^T t = (-0.2, 0.1, -0.3).
  EXPECT_LT((camera.Center() - Eigen::Vector3d(-0.2, 0.1, -0.3)).norm(), 1e-12);
  const DatasetView& b = d.views[1];
  EXPECT_EQ(b.camera.distortion, (std::vector<double>{-0.1, 0.01, 0.001, -0.002}));
  EXPECT_DOUBLE_EQ(b.cam_from_world.translation.z(), 2.0);
  EXPECT_EQ(d.extra["source"]["model_format"], "binary");
  EXPECT_EQ(a.extra.at("colmap_image_id"), 11);
}

TEST(ImportColmapBinary, TextAndBinaryOfOneModelGiveTheSameDataset) {
  TempDir tmp;
  const fs::path bin_model = tmp.path() / "bin" / "sparse";
  const fs::path txt_model = tmp.path() / "txt" / "sparse";
  WriteBinaryModel(bin_model);
  fs::create_directories(txt_model);
  std::ofstream(txt_model / "cameras.txt") << "7 PINHOLE 640 480 500 510 320.5 240\n"
                                              "3 OPENCV 640 480 600 600 320 240 -0.1 0.01 0.001 -0.002\n";
  std::ofstream(txt_model / "images.txt") << "11 0.70710678118654757 0 0 0.70710678118654757 0.1 0.2 0.3 7 a.png\n"
                                              "12.5 30.25 -1 12.5 30.25 42\n"
                                              "4 1 0 0 0 0 0 2 3 b.png\n\n";
  for (const char* project : {"bin", "txt"})
    for (const char* image : {"a.png", "b.png"}) WriteImage(tmp.path() / project / "images" / image, 640, 480);
  ImportOptions options;
  options.format = ImportFormat::kColmap;
  options.progress = false;
  options.input = bin_model;
  options.out_dir = tmp.path() / "out_bin";
  ImportDataset(options);
  options.input = txt_model;
  options.out_dir = tmp.path() / "out_txt";
  ImportDataset(options);
  const Dataset b = ReadDataset(tmp.path() / "out_bin"), t = ReadDataset(tmp.path() / "out_txt");
  ASSERT_EQ(b.views.size(), t.views.size());
  for (std::size_t i = 0; i < b.views.size(); ++i) {
    EXPECT_EQ(b.views[i].name, t.views[i].name);
    EXPECT_NEAR((b.views[i].camera.K() - t.views[i].camera.K()).norm(), 0.0, 1e-12);
    EXPECT_EQ(b.views[i].camera.distortion, t.views[i].camera.distortion);
    EXPECT_LT(b.views[i].cam_from_world.rotation.angularDistance(t.views[i].cam_from_world.rotation), 1e-12);
    EXPECT_LT((b.views[i].cam_from_world.translation - t.views[i].cam_from_world.translation).norm(), 1e-15);
  }
}

TEST(ImportColmapBinary, CorruptOrUnsupportedModelsAreErrorsNamingTheFile) {
  TempDir tmp;
  const fs::path model = tmp.path() / "m";
  WriteImage(model / "a.png", 640, 480);
  WriteImage(model / "b.png", 640, 480);
  ImportOptions options;
  options.format = ImportFormat::kColmap;
  options.input = model;
  options.image_dir = model;
  options.out_dir = tmp.path() / "out";
  options.progress = false;
  // Truncated images.bin.
  WriteBinaryModel(model);
  {
    std::ifstream in(model / "images.bin", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_EQ(bytes.size(), 212u);  // 8 + 126 (image 11, two 2-D points) + 78 (image 4)
    std::ofstream(model / "images.bin", std::ios::binary | std::ios::trunc).write(bytes.data(), 180);
  }
  std::string message = ImportFailure(options);
  EXPECT_NE(message.find((model / "images.bin").string() + ": truncated at byte"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(options.out_dir / "dataset.json"));
  // A fisheye camera (model id 5) is not supported: an error, not a pinhole guess.
  WriteBinaryModel(model);
  Bin cameras;
  cameras.Put<std::uint64_t>(1).Put<std::int32_t>(7).Put<std::int32_t>(5).Put<std::uint64_t>(640).Put<std::uint64_t>(480);
  for (double p : {500.0, 500.0, 320.0, 240.0, 0.1, 0.0, 0.0, 0.0}) cameras.Put(p);
  cameras.Write(model / "cameras.bin");
  message = ImportFailure(options);
  EXPECT_NE(message.find("camera model 'OPENCV_FISHEYE' is not supported"), std::string::npos) << message;
  EXPECT_NE(message.find((model / "cameras.bin").string()), std::string::npos) << message;
  // Trailing bytes (not a model file).
  WriteBinaryModel(model);
  std::ofstream(model / "cameras.bin", std::ios::binary | std::ios::app) << "xyz";
  message = ImportFailure(options);
  EXPECT_NE(message.find("3 bytes after the last camera"), std::string::npos) << message;
  // Only one half of a model.
  fs::remove(model / "images.bin");
  message = ImportFailure(options);
  EXPECT_NE(message.find("needs both cameras and images of one format"), std::string::npos) << message;
}

// A nerfstudio-style capture: transforms.json in the folder, fl_x/fl_y/cx/cy/w/h and OpenCV
// distortion at the top, one frame overriding its intrinsics, mask_path masks.
fs::path WriteNerfstudio(const fs::path& dir, const Json& extra_top = Json::object(),
                         const Json& extra_frame = Json::object()) {
  fs::create_directories(dir / "images");
  fs::create_directories(dir / "masks");
  Json root = {{"camera_model", "OPENCV"}, {"fl_x", 100.0}, {"fl_y", 101.0}, {"cx", 32.0}, {"cy", 24.0},
               {"w", 64},                  {"h", 48},       {"k1", -0.05},  {"k2", 0.01}, {"p1", 0.001},
               {"p2", -0.0005}};
  for (auto& [k, v] : extra_top.items()) root[k] = v;
  Json frames = Json::array();
  for (int i = 0; i < 2; ++i) {
    const std::string name = "frame_" + std::to_string(i);
    WriteImage(dir / "images" / (name + ".png"), 64, 48);
    cv::Mat mask(48, 64, CV_8UC1, cv::Scalar(0));
    cv::rectangle(mask, cv::Rect(10 + i, 8, 20, 16), cv::Scalar(1), cv::FILLED);  // 0/1
    cv::imwrite((dir / "masks" / (name + ".png")).string(), mask);
    Json frame = {{"file_path", "images/" + name + ".png"},
                  {"mask_path", "masks/" + name + ".png"},
                  {"transform_matrix", {{1, 0, 0, 0.1 * i}, {0, 1, 0, 0}, {0, 0, 1, 3}, {0, 0, 0, 1}}}};
    if (i == 1) {
      frame["fl_x"] = 120.0;
      frame["cx"] = 31.0;
      frame["k1"] = -0.07;
      for (auto& [k, v] : extra_frame.items()) frame[k] = v;
    }
    frames.push_back(frame);
  }
  root["frames"] = frames;
  std::ofstream(dir / "transforms.json") << root.dump(2);
  return dir;
}

TEST(ImportNerfstudio, PerFrameIntrinsicsDistortionAndMasksFromAFolder) {
  TempDir tmp;
  const fs::path dir = WriteNerfstudio(tmp.path() / "capture");
  ImportOptions options;
  options.format = ImportFormat::kNerf;
  options.input = dir;  // a folder without transforms_train.json: transforms.json
  options.out_dir = tmp.path() / "out";
  options.progress = false;
  const ImportSummary summary = ImportDataset(options);
  EXPECT_EQ(summary.views, 2);
  EXPECT_EQ(summary.views_with_mask, 2);
  const Dataset d = ReadDataset(options.out_dir);
  const CameraIntrinsics& c0 = d.views[0].camera;
  const CameraIntrinsics& c1 = d.views[1].camera;
  EXPECT_DOUBLE_EQ(c0.fx, 100.0);
  EXPECT_DOUBLE_EQ(c0.fy, 101.0);
  EXPECT_DOUBLE_EQ(c0.cx, 31.5);  // corner origin minus 0.5
  EXPECT_DOUBLE_EQ(c0.cy, 23.5);
  EXPECT_EQ(c0.distortion, (std::vector<double>{-0.05, 0.01, 0.001, -0.0005}));
  // The second frame's own values win; the others come from the top.
  EXPECT_DOUBLE_EQ(c1.fx, 120.0);
  EXPECT_DOUBLE_EQ(c1.fy, 101.0);
  EXPECT_DOUBLE_EQ(c1.cx, 30.5);
  EXPECT_EQ(c1.distortion, (std::vector<double>{-0.07, 0.01, 0.001, -0.0005}));
  // Masks from mask_path (0/1 in the file, 0/255 in the dataset), not from alpha.
  for (int i = 0; i < 2; ++i) {
    const cv::Mat mask = ReadViewMask(d, i);
    cv::Mat expected(48, 64, CV_8UC1, cv::Scalar(0));
    cv::rectangle(expected, cv::Rect(10 + i, 8, 20, 16), cv::Scalar(255), cv::FILLED);
    EXPECT_EQ(cv::countNonZero(mask != expected), 0) << "view " << i;
  }
  // OpenGL -> OpenCV: the identity camera-to-world looks down -z from z = 3.
  const Camera cam{c0, d.views[0].cam_from_world};
  EXPECT_LT((cam.Center() - Eigen::Vector3d(0, 0, 3)).norm(), 1e-12);
  EXPECT_GT(cam.Depth(Eigen::Vector3d::Zero()), 0);
  EXPECT_EQ(d.extra["source"]["per_frame_intrinsics"], true);
}

TEST(ImportNerfstudio, UnsupportedItemsAreErrorsNotDropped) {
  struct Case {
    Json top, frame;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {{{"camera_model", "OPENCV_FISHEYE"}}, Json::object(), "camera_model 'OPENCV_FISHEYE' is not supported"},
      {Json::object(), {{"k4", 0.02}}, "'k4' (fisheye distortion) is not supported"},
      {{{"w", 80}}, Json::object(), "but w, h say 80x48"},
      {Json::object(), {{"mask_path", "masks/none.png"}}, "mask 'masks/none.png' not found"},
  };
  for (const Case& c : cases) {
    TempDir tmp;
    const fs::path dir = WriteNerfstudio(tmp.path() / "capture", c.top, c.frame);
    ImportOptions options;
    options.format = ImportFormat::kNerf;
    options.input = dir;
    options.out_dir = tmp.path() / "out";
    options.progress = false;
    const std::string message = ImportFailure(options);
    EXPECT_NE(message.find(c.expected), std::string::npos) << message;
    EXPECT_NE(message.find((dir / "transforms.json").string()), std::string::npos) << message;
    EXPECT_FALSE(fs::exists(options.out_dir / "dataset.json"));
  }
}

}  // namespace
}  // namespace fvg
