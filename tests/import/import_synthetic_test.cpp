// fvg-import on small synthetic inputs written by the tests: hand-made cameras with known K, R,
// t written as COLMAP text models and as 3x4 matrices must round trip exactly; malformed inputs
// must fail with an fvg::Error naming the file and line and leave no dataset.json.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iomanip>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "fvg/core/error.h"
#include "fvg/import/import.h"
#include "fvg/io/dataset.h"
#include "fvg/io/image_io.h"
#include "fvg_test.h"

namespace fvg {
namespace {

namespace fs = std::filesystem;
using fvg::testing::TempDir;

void WriteText(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

// A small test image with a recognisable pattern (a bright square).
void WriteTestImage(const fs::path& path, int width, int height, int channels = 3) {
  fs::create_directories(path.parent_path());
  cv::Mat image(height, width, channels == 1 ? CV_8UC1 : CV_8UC3, cv::Scalar::all(20));
  image(cv::Rect(width / 4, height / 4, width / 2, height / 2)).setTo(cv::Scalar::all(200));
  ASSERT_TRUE(cv::imwrite(path.string(), image));
}

cv::Mat WriteTestMask(const fs::path& path, int width, int height) {
  fs::create_directories(path.parent_path());
  cv::Mat mask = cv::Mat::zeros(height, width, CV_8UC1);
  cv::circle(mask, cv::Point(width / 2, height / 2), height / 3, cv::Scalar(1), -1);  // 0/1 input
  EXPECT_TRUE(cv::imwrite(path.string(), mask));
  return mask;
}

struct HandCamera {
  std::string name;
  CameraIntrinsics intrinsics;
  Rigid3d cam_from_world;
};

// Three cameras with hand-chosen K and poses (rotations from axis-angle, unit quaternions).
std::vector<HandCamera> HandCameras() {
  std::vector<HandCamera> cameras(3);
  const auto pose = [](double angle, Eigen::Vector3d axis, Eigen::Vector3d t) {
    return Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis.normalized())), t);
  };
  cameras[0] = {"cam0", {64, 48, 70.0, 70.0, 31.25, 23.5, {}}, pose(0.3, {0, 1, 0}, {0.1, -0.2, 0.8})};
  cameras[1] = {"cam1", {64, 48, 65.5, 66.25, 30.0, 24.75, {}}, pose(1.1, {1, 1, 0}, {-0.05, 0.02, 1.2})};
  cameras[2] = {"cam2", {64, 48, 80.0, 79.0, 32.5, 22.0, {}}, pose(-2.0, {0.2, -1, 0.5}, {0.0, 0.3, 0.9})};
  return cameras;
}

std::string Number(double v) {
  std::ostringstream s;
  s << std::setprecision(17) << v;
  return s.str();
}

// COLMAP text model: PINHOLE, SIMPLE_RADIAL and OPENCV cameras, one image each; COLMAP's
// principal point is in corner-origin pixels (ours + 0.5).
fs::path WriteColmapModel(const fs::path& root, const std::vector<HandCamera>& cams) {
  const fs::path model = root / "sparse" / "0";
  std::ostringstream cameras;
  cameras << "# Camera list with one line of data per camera:\n#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n";
  const auto& c0 = cams[0].intrinsics;
  const auto& c1 = cams[1].intrinsics;
  const auto& c2 = cams[2].intrinsics;
  cameras << "1 PINHOLE 64 48 " << Number(c0.fx) << " " << Number(c0.fy) << " " << Number(c0.cx + 0.5) << " "
          << Number(c0.cy + 0.5) << "\n";
  cameras << "2 SIMPLE_RADIAL 64 48 " << Number(c1.fx) << " " << Number(c1.cx + 0.5) << " " << Number(c1.cy + 0.5)
          << " -0.125\n";
  cameras << "3 OPENCV 64 48 " << Number(c2.fx) << " " << Number(c2.fy) << " " << Number(c2.cx + 0.5) << " "
          << Number(c2.cy + 0.5) << " -0.2 0.05 0.001 -0.002\n";
  WriteText(model / "cameras.txt", cameras.str());

  std::ostringstream images;
  images << "# Image list with two lines of data per image:\n#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
            "#   POINTS2D[] as (X, Y, POINT3D_ID)\n";
  for (int i = 0; i < 3; ++i) {
    const Rigid3d& p = cams[i].cam_from_world;
    images << (i + 1) << " " << Number(p.rotation.w()) << " " << Number(p.rotation.x()) << " "
           << Number(p.rotation.y()) << " " << Number(p.rotation.z()) << " " << Number(p.translation.x()) << " "
           << Number(p.translation.y()) << " " << Number(p.translation.z()) << " " << (i + 1) << " "
           << cams[i].name << ".jpg\n";
    // The 2-D point line: empty for one image (COLMAP writes an empty line then).
    images << (i == 1 ? "" : "12.5 20.25 -1 30.0 11.0 7") << "\n";
  }
  WriteText(model / "images.txt", images.str());
  for (const auto& c : cams) WriteTestImage(root / "images" / (c.name + ".jpg"), 64, 48);
  return model;
}

TEST(ImportColmap, HandMadeModelRoundTripsExactly) {
  TempDir tmp;
  const auto cams = HandCameras();
  const fs::path model = WriteColmapModel(tmp.path() / "project", cams);
  // Masks in the COLMAP convention NAME.png (cam0, cam2) and NAME (cam1).
  const cv::Mat mask0 = WriteTestMask(tmp.path() / "masks" / "cam0.jpg.png", 64, 48);
  WriteTestMask(tmp.path() / "masks" / "cam2.jpg.png", 64, 48);
  fs::create_directories(tmp.path() / "masks");
  {  // PNG content under the image's own name (imread goes by content)
    std::vector<uchar> png;
    cv::imencode(".png", mask0 * 255, png);
    std::ofstream(tmp.path() / "masks" / "cam1.jpg", std::ios::binary).write(reinterpret_cast<const char*>(png.data()), png.size());
  }

  ImportOptions options;
  options.format = ImportFormat::kColmap;
  options.input = model;
  options.out_dir = tmp.path() / "out";
  options.mask_dir = tmp.path() / "masks";
  options.progress = false;
  const ImportSummary summary = ImportDataset(options);
  EXPECT_EQ(summary.views, 3);
  EXPECT_EQ(summary.views_with_mask, 3);
  EXPECT_EQ(summary.images_copied, 3);

  const Dataset dataset = ReadDataset(options.out_dir);
  ASSERT_EQ(dataset.views.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    const DatasetView& v = dataset.views[i];
    const CameraIntrinsics& truth = cams[i].intrinsics;
    EXPECT_EQ(v.name, cams[i].name);
    EXPECT_EQ(v.camera.width, 64);
    EXPECT_EQ(v.camera.height, 48);
    EXPECT_DOUBLE_EQ(v.camera.fx, truth.fx);
    EXPECT_DOUBLE_EQ(v.camera.fy, i == 1 ? truth.fx : truth.fy);  // SIMPLE_RADIAL: one focal length
    EXPECT_NEAR(v.camera.cx, truth.cx, 1e-12);
    EXPECT_NEAR(v.camera.cy, truth.cy, 1e-12);
    EXPECT_LT(v.cam_from_world.rotation.angularDistance(cams[i].cam_from_world.rotation), 1e-12);
    EXPECT_LT((v.cam_from_world.translation - cams[i].cam_from_world.translation).norm(), 1e-15);
    cv::Mat differ;
    cv::compare(ReadViewImage(dataset, i), cv::imread((model / "../../images" / (v.name + ".jpg")).string()), differ, cv::CMP_NE);
    EXPECT_EQ(cv::countNonZero(differ.reshape(1)), 0);
    // Masks are 0/255 and where they were written.
    const cv::Mat mask = cv::imread(dataset.MaskPath(i).string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(mask.type(), CV_8UC1);
    EXPECT_EQ(cv::countNonZero((mask != 0) & (mask != 255)), 0);
    EXPECT_EQ(cv::countNonZero((mask > 0) != (mask0 > 0)), 0) << v.name;
  }
  const std::vector<double> d1{-0.125, 0, 0, 0};
  const std::vector<double> d2{-0.2, 0.05, 0.001, -0.002};
  const auto trim = [](std::vector<double> d) {  // the writer may pad to 5 coefficients
    while (d.size() > 4 && d.back() == 0) d.pop_back();
    return d;
  };
  EXPECT_EQ(trim(dataset.views[1].camera.distortion), d1);
  EXPECT_EQ(trim(dataset.views[2].camera.distortion), d2);
  EXPECT_FALSE(dataset.views[0].camera.HasDistortion());
}

Eigen::Matrix<double, 3, 4> ProjectionOf(const HandCamera& c, double scale) {
  return scale * c.intrinsics.K() * c.cam_from_world.Matrix3x4();
}

void ExpectCamerasMatch(const Dataset& dataset, const std::vector<HandCamera>& cams) {
  ASSERT_EQ(dataset.views.size(), cams.size());
  for (std::size_t i = 0; i < cams.size(); ++i) {
    const DatasetView& v = dataset.views[i];
    EXPECT_EQ(v.name, cams[i].name);
    EXPECT_EQ(v.camera.width, 64);
    EXPECT_NEAR(v.camera.fx, cams[i].intrinsics.fx, 1e-9);
    EXPECT_NEAR(v.camera.fy, cams[i].intrinsics.fy, 1e-9);
    EXPECT_NEAR(v.camera.cx, cams[i].intrinsics.cx, 1e-9);
    EXPECT_NEAR(v.camera.cy, cams[i].intrinsics.cy, 1e-9);
    EXPECT_LT(v.cam_from_world.rotation.angularDistance(cams[i].cam_from_world.rotation), 1e-12);
    EXPECT_LT((v.cam_from_world.translation - cams[i].cam_from_world.translation).norm(), 1e-12);
  }
}

TEST(ImportPMatrices, FolderOfMatrixFilesRoundTrips) {
  TempDir tmp;
  const auto cams = HandCameras();
  const double scales[3] = {1.0, -2.5, 0.001};  // P is defined up to a scale of either sign
  for (int i = 0; i < 3; ++i) {
    const Eigen::Matrix<double, 3, 4> P = ProjectionOf(cams[i], scales[i]);
    std::ostringstream text;
    text << "# P = K [R | t]\n";
    for (int r = 0; r < 3; ++r) text << Number(P(r, 0)) << " " << Number(P(r, 1)) << " " << Number(P(r, 2)) << " " << Number(P(r, 3)) << "\n";
    WriteText(tmp.path() / "in" / (cams[i].name + ".txt"), text.str());
    WriteTestImage(tmp.path() / "in" / "images" / (cams[i].name + ".png"), 64, 48);
  }
  WriteText(tmp.path() / "in" / "README.txt", "not a matrix\n");
  WriteTestMask(tmp.path() / "masks" / "cam1.png.png", 64, 48);
  WriteTestMask(tmp.path() / "masks" / "cam0.png", 64, 48);
  WriteTestMask(tmp.path() / "masks" / "cam2.png", 64, 48);
  ImportOptions options;
  options.format = ImportFormat::kPMatrices;
  options.input = tmp.path() / "in";
  options.out_dir = tmp.path() / "out";
  options.mask_dir = tmp.path() / "masks";
  options.progress = false;
  ImportDataset(options);
  const Dataset dataset = ReadDataset(options.out_dir);
  ExpectCamerasMatch(dataset, cams);
  EXPECT_TRUE(dataset.AllViewsHaveMasks());
}

TEST(ImportPMatrices, ListFileRoundTripsAndMaxViewsAndScale) {
  TempDir tmp;
  const auto cams = HandCameras();
  std::ostringstream list;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Matrix<double, 3, 4> P = ProjectionOf(cams[i], 1.0);
    list << cams[i].name;  // no extension: found as NAME.png
    for (int k = 0; k < 12; ++k) list << " " << Number(P(k / 4, k % 4));
    list << "\n";
    WriteTestImage(tmp.path() / "in" / (cams[i].name + ".png"), 64, 48);
  }
  WriteText(tmp.path() / "in" / "cameras.txt", list.str());
  ImportOptions options;
  options.format = ImportFormat::kPMatrices;
  options.input = tmp.path() / "in" / "cameras.txt";
  options.out_dir = tmp.path() / "out";
  options.progress = false;
  ImportDataset(options);
  ExpectCamerasMatch(ReadDataset(options.out_dir), cams);

  // --max-views 2 --image-scale 0.5: 32x24 images, K scaled with pixel centres kept
  // (x_new + 0.5 = 0.5 * (x_old + 0.5)).
  options.out_dir = tmp.path() / "half";
  options.max_views = 2;
  options.scale = 0.5;
  ImportDataset(options);
  const Dataset half = ReadDataset(options.out_dir);
  ASSERT_EQ(half.views.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(half.views[i].camera.width, 32);
    EXPECT_EQ(half.views[i].camera.height, 24);
    EXPECT_NEAR(half.views[i].camera.fx, 0.5 * cams[i].intrinsics.fx, 1e-9);
    EXPECT_NEAR(half.views[i].camera.cx, 0.5 * (cams[i].intrinsics.cx + 0.5) - 0.5, 1e-9);
    EXPECT_EQ(ReadViewImage(half, i).cols, 32);
  }
}

// ---- malformed inputs ----

// A tiny Middlebury-style folder: two 64x48 images and a par file whose second camera line is
// `line2` (the file's line 3).
fs::path WriteMiddlebury(const fs::path& dir, const std::string& line2) {
  WriteTestImage(dir / "a0001.png", 64, 48);
  WriteTestImage(dir / "a0002.png", 64, 48);
  WriteText(dir / "a_par.txt", "2\na0001.png 70 0 31.5 0 70 23.5 0 0 1 1 0 0 0 1 0 0 0 1 0 0 1\n" + line2 + "\n");
  return dir;
}

std::string ImportError(const ImportOptions& options) {
  try {
    ImportDataset(options);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

struct BadCase {
  const char* what;
  std::string line;
  const char* message;
};

TEST(ImportErrors, MalformedMiddleburyLinesNameFileAndLine) {
  const BadCase cases[] = {
      {"short line", "a0002.png 70 0 31.5 0 70 23.5 0 0 1 1 0 0 0 1 0 0 0 1 0 0", "expected 22 fields"},
      {"not a number", "a0002.png 70 0 31.5 0 70 23.5 0 0 1 1 0 0 0 1 0 0 0 1 0 0 x1", "is not a number"},
      {"NaN", "a0002.png 70 0 31.5 0 70 23.5 0 0 1 1 0 0 0 1 0 0 0 nan 0 0 1", "not finite"},
      {"non-rotation", "a0002.png 70 0 31.5 0 70 23.5 0 0 1 1 0 0 0 1.1 0 0 0 1 0 0 1", "not a rotation"},
      {"reflection", "a0002.png 70 0 31.5 0 70 23.5 0 0 1 -1 0 0 0 1 0 0 0 1 0 0 1", "not a rotation"},
      {"missing image", "a0009.png 70 0 31.5 0 70 23.5 0 0 1 1 0 0 0 1 0 0 0 1 0 0 1", "not found"},
  };
  for (const BadCase& c : cases) {
    TempDir tmp;
    const fs::path dir = WriteMiddlebury(tmp.path() / "in", c.line);
    ImportOptions options;
    options.format = ImportFormat::kMiddlebury;
    options.input = dir;
    options.out_dir = tmp.path() / "out";
    options.progress = false;
    const std::string message = ImportError(options);
    EXPECT_NE(message.find((dir / "a_par.txt").string() + ":3:"), std::string::npos) << c.what << ": " << message;
    EXPECT_NE(message.find(c.message), std::string::npos) << c.what << ": " << message;
    EXPECT_FALSE(fs::exists(options.out_dir / "dataset.json")) << c.what;
  }
  // The good file imports (the cases above fail for their one defect only).
  TempDir tmp;
  ImportOptions options;
  options.format = ImportFormat::kMiddlebury;
  options.input = WriteMiddlebury(tmp.path() / "in", "a0002.png 70 0 31.5 0 70 23.5 0 0 1 1 0 0 0 1 0 0 0 1 0 0 1");
  options.out_dir = tmp.path() / "out";
  options.progress = false;
  EXPECT_EQ(ImportDataset(options).views, 2);
  EXPECT_TRUE(fs::exists(options.out_dir / "dataset.json"));
}

TEST(ImportErrors, ColmapNanAndMaskOfAnotherSizeLeaveNoDataset) {
  TempDir tmp;
  const auto cams = HandCameras();
  const fs::path model = WriteColmapModel(tmp.path() / "project", cams);
  ImportOptions options;
  options.format = ImportFormat::kColmap;
  options.input = model;
  options.out_dir = tmp.path() / "out";
  options.progress = false;

  // A stale dataset.json from an earlier import must not survive a failed one.
  WriteText(options.out_dir / "dataset.json", "{}");
  WriteTestMask(tmp.path() / "masks" / "cam0.jpg.png", 64, 48);
  WriteTestMask(tmp.path() / "masks" / "cam1.jpg.png", 32, 24);  // another size
  WriteTestMask(tmp.path() / "masks" / "cam2.jpg.png", 64, 48);
  options.mask_dir = tmp.path() / "masks";
  std::string message = ImportError(options);
  EXPECT_NE(message.find("cam1.jpg.png"), std::string::npos) << message;
  EXPECT_NE(message.find("mask is 32x24"), std::string::npos) << message;
  EXPECT_NE(message.find((model / "images.txt").string() + ":6"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(options.out_dir / "dataset.json"));
  EXPECT_FALSE(fs::exists(options.out_dir / "images" / "cam0.jpg"));  // written files removed again

  // A missing mask.
  fs::remove(tmp.path() / "masks" / "cam1.jpg.png");
  message = ImportError(options);
  EXPECT_NE(message.find((model / "images.txt").string() + ":6: no mask for 'cam1.jpg'"), std::string::npos) << message;

  // NaN in images.txt (line 4 is the first image line).
  options.mask_dir.clear();
  std::ifstream in(model / "images.txt");
  std::stringstream text;
  text << in.rdbuf();
  std::string images = text.str();
  const std::size_t tz_end = images.find(" 1 cam0.jpg");
  const std::size_t tz_begin = images.rfind(' ', tz_end - 1) + 1;
  images.replace(tz_begin, tz_end - tz_begin, "nan");
  WriteText(model / "images.txt", images);
  message = ImportError(options);
  EXPECT_NE(message.find((model / "images.txt").string() + ":4:"), std::string::npos) << message;
  EXPECT_NE(message.find("not finite"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(options.out_dir / "dataset.json"));

  // A bad camera line.
  WriteText(model / "cameras.txt", "1 PINHOLE 64 48 70 70 32\n");
  message = ImportError(options);
  EXPECT_NE(message.find((model / "cameras.txt").string() + ":1: camera model PINHOLE needs 4"), std::string::npos) << message;
}

TEST(ImportErrors, PMatrixFileNamesLineOfBadValue) {
  TempDir tmp;
  WriteTestImage(tmp.path() / "in" / "v.png", 64, 48);
  WriteText(tmp.path() / "in" / "v.txt", "70 0 31.5 0\n0 70 23.5 0\n0 0 inf 1\n");
  ImportOptions options;
  options.format = ImportFormat::kPMatrices;
  options.input = tmp.path() / "in";
  options.out_dir = tmp.path() / "out";
  options.progress = false;
  std::string message = ImportError(options);
  EXPECT_NE(message.find((tmp.path() / "in" / "v.txt").string() + ":3: P(3,3)"), std::string::npos) << message;
  WriteText(tmp.path() / "in" / "v.txt", "70 0 31.5 0\n0 70 23.5 0\n");
  message = ImportError(options);
  EXPECT_NE(message.find("expected 3 lines of 4 numbers"), std::string::npos) << message;
  // A degenerate P (rank-deficient left block).
  WriteText(tmp.path() / "in" / "v.txt", "1 0 0 0\n0 1 0 0\n1 1 0 1\n");
  message = ImportError(options);
  EXPECT_NE(message.find((tmp.path() / "in" / "v.txt").string() + ":1:"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(options.out_dir / "dataset.json"));
}

TEST(ImportApp, FailsWithOneLineNamingFileAndLine) {
  const fs::path app = fvg::testing::BinDir() / "fvg-import";
  if (!fs::exists(app)) GTEST_SKIP() << "fvg-import not built";
  TempDir tmp;
  const fs::path dir = WriteMiddlebury(tmp.path() / "in", "a0002.png 70 0 31.5 0 70 23.5 0 0 1 1 0 0 0 1 0 0 0 1 0 nan 1");
  const fs::path err = tmp.path() / "stderr.txt";
  const std::string command = app.string() + " --format middlebury --input " + dir.string() + " --out " +
                              (tmp.path() / "out").string() + " 2> " + err.string();
  const int status = std::system(command.c_str());
  EXPECT_NE(status, 0);
  std::ifstream in(err);
  std::string first, second;
  std::getline(in, first);
  EXPECT_FALSE(std::getline(in, second)) << "more than one line: " << second;
  EXPECT_NE(first.find("fvg-import: error: " + (dir / "a_par.txt").string() + ":3:"), std::string::npos) << first;
  EXPECT_FALSE(fs::exists(tmp.path() / "out" / "dataset.json"));

  // Success: exit 0, dataset.json and summary.json.
  const fs::path good = WriteMiddlebury(tmp.path() / "in2", "a0002.png 70 0 31.5 0 70 23.5 0 0 1 1 0 0 0 1 0 0 0 1 0 0 1");
  EXPECT_EQ(std::system((app.string() + " --quiet --format middlebury --input " + good.string() + " --out " +
                         (tmp.path() / "out2").string()).c_str()), 0);
  EXPECT_TRUE(fs::exists(tmp.path() / "out2" / "dataset.json"));
  EXPECT_TRUE(fs::exists(tmp.path() / "out2" / "summary.json"));
}

}  // namespace
}  // namespace fvg
