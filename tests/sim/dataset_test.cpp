// RenderDataset: write -> ReadDataset round trip, pose-error magnitudes, determinism,
// silhouette errors, and the fvg-render app.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <cstdlib>
#include <opencv2/core.hpp>

#include "fvg/core/fs.h"
#include "fvg/io/dataset.h"
#include "fvg/io/image_io.h"
#include "fvg/io/mesh_io.h"
#include "fvg/sim/noise.h"
#include "fvg/sim/objects.h"
#include "fvg/sim/render_dataset.h"
#include "fvg_test.h"
#include "pose_helpers.h"

namespace fvg {
namespace {
using sim_test::CenterOf;
using sim_test::Deg;

TEST(PoseError, PerViewMagnitudesAreExact) {
  std::mt19937_64 rng(5);
  const Rigid3d truth = LookAtStation(Eigen::Vector3d(0.2, -0.1, 0.3), Eigen::Vector3d(0, 0, 0.05));
  for (double deg : {0.1, 0.5, 2.0, 10.0}) {
    for (double m : {0.0005, 0.002, 0.01}) {
      PoseErrorOptions options;
      options.rotation_deg = deg;
      options.translation_m = m;
      const Rigid3d given = PerturbPose(truth, options, Rigid3d(), &rng);
      // Independent measures: angle from the rotation matrices' trace, centres from -R^T t.
      const Eigen::Matrix3d relative = given.RotationMatrix() * truth.RotationMatrix().transpose();
      const double angle = std::acos(std::clamp((relative.trace() - 1.0) / 2.0, -1.0, 1.0));
      EXPECT_NEAR(Deg(angle), deg, 1e-6 * std::max(1.0, deg));
      const Eigen::Vector3d c_given = -given.RotationMatrix().transpose() * given.translation;
      const Eigen::Vector3d c_true = -truth.RotationMatrix().transpose() * truth.translation;
      EXPECT_NEAR((c_given - c_true).norm(), m, 1e-12);
    }
  }
}

TEST(PoseError, AxesAreRandomAndIndependent) {
  std::mt19937_64 rng(9);
  const Rigid3d truth;
  PoseErrorOptions options;
  options.rotation_deg = 1.0;
  Eigen::Vector3d mean_axis = Eigen::Vector3d::Zero();
  const int n = 400;
  for (int i = 0; i < n; ++i) {
    const Rigid3d given = PerturbPose(truth, options, Rigid3d(), &rng);
    const Eigen::AngleAxisd aa(given.rotation);
    mean_axis += aa.axis() * (aa.angle() > 0 ? 1 : -1);
  }
  EXPECT_LT((mean_axis / n).norm(), 0.15);  // uniform on the sphere: mean ~ 0 (sd ~ 0.03)
}

TEST(PoseError, HandEyeOffsetIsSharedWithExactMagnitude) {
  std::mt19937_64 rng(11);
  PoseErrorOptions options;
  options.hand_eye_rotation_deg = 1.5;
  options.hand_eye_translation_m = 0.004;
  const Rigid3d hand_eye = DrawHandEyeOffset(options, &rng);
  for (const auto& s : PaperStations({}, Eigen::Vector3d(0, 0, 0.05))) {
    const Rigid3d given = PerturbPose(s.cam_from_world, options, hand_eye, &rng);
    // world_from_cam_true^-1 * world_from_cam_given is the same camera-frame offset every view.
    const Rigid3d offset = s.cam_from_world * given.Inverse();
    EXPECT_NEAR(Deg(RotationAngle(offset.rotation, Eigen::Quaterniond::Identity())), 1.5, 1e-9);
    EXPECT_NEAR(offset.translation.norm(), 0.004, 1e-12);
    EXPECT_NEAR((offset.translation - hand_eye.translation).norm(), 0.0, 1e-12);
    EXPECT_NEAR((CenterOf(given) - CenterOf(s.cam_from_world)).norm(), 0.004, 1e-12);
  }
}

RenderDatasetOptions SmallOptions() {
  RenderDatasetOptions options;
  options.intrinsics = DefaultIntrinsics(80, 60, 100);
  options.progress = false;
  return options;
}

TEST(RenderDataset, WriteReadRoundTrip) {
  testing::TempDir tmp;
  Scene scene;
  scene.object = MakeObject("cube", {});
  const Renderer renderer(scene);
  const auto stations = PaperStations({}, Eigen::Vector3d(0, 0, 0.04));
  RenderDatasetOptions options = SmallOptions();
  options.pose_error.rotation_deg = 0.7;
  options.pose_error.translation_m = 0.003;
  options.write_depth = true;
  const auto summary = RenderDataset(renderer, stations, options, tmp.path());
  EXPECT_EQ(summary.views, 13u);
  EXPECT_EQ(summary.rays_cast, 13u * 80 * 60);

  const Dataset read = ReadDataset(tmp.path());
  ASSERT_EQ(read.views.size(), 13u);
  EXPECT_TRUE(read.AllViewsHaveMasks());
  for (std::size_t i = 0; i < read.views.size(); ++i) {
    SCOPED_TRACE(i);
    const DatasetView& v = read.views[i];
    EXPECT_EQ(v.camera.width, 80);
    EXPECT_EQ(v.camera.height, 60);
    EXPECT_DOUBLE_EQ(v.camera.fx, 100.0);
    EXPECT_DOUBLE_EQ(v.camera.cx, 39.5);
    ASSERT_TRUE(v.cam_from_world_true.has_value());
    // The true pose is the station, the given one off by exactly the requested error.
    EXPECT_NEAR(Deg(RotationAngle(v.cam_from_world_true->rotation, stations[i].cam_from_world.rotation)), 0.0, 1e-6);
    EXPECT_NEAR((v.cam_from_world_true->translation - stations[i].cam_from_world.translation).norm(), 0.0, 1e-9);
    EXPECT_NEAR(Deg(RotationAngle(v.cam_from_world.rotation, v.cam_from_world_true->rotation)), 0.7, 1e-5);
    EXPECT_NEAR((CenterOf(v.cam_from_world) - CenterOf(*v.cam_from_world_true)).norm(), 0.003, 1e-8);
    const cv::Mat image = ReadViewImage(read, i);
    const cv::Mat mask = ReadViewMask(read, i);
    EXPECT_EQ(image.cols, 80);
    EXPECT_GT(cv::countNonZero(mask), 50);  // the cube is seen from every station
    EXPECT_TRUE(std::filesystem::exists(tmp.path() / "depth" / (v.name + ".png")));
  }
  const TriangleMesh truth = ReadMesh(read.GroundTruthMeshPath());
  EXPECT_NEAR(truth.SignedVolume(), 0.08 * 0.08 * 0.08, 1e-9);
  EXPECT_TRUE(std::filesystem::exists(tmp.path() / "object.ply"));
}

TEST(RenderDataset, DeterministicGivenSeed) {
  testing::TempDir a, b, c;
  Scene scene;
  scene.object = MakeObject("cylinder", {});
  scene.texture.kind = TextureKind::kNoise;
  const Renderer renderer(scene);
  StationOptions so;
  so.n1 = 2;
  so.n2 = 2;
  const auto stations = PaperStations(so, Eigen::Vector3d(0, 0, 0.06));
  RenderDatasetOptions options = SmallOptions();
  options.render.noise_sigma = 4.0;
  options.pose_error.rotation_deg = 1.0;
  options.seed = 42;
  RenderDataset(renderer, stations, options, a.path());
  RenderDataset(renderer, stations, options, b.path());
  options.seed = 43;
  RenderDataset(renderer, stations, options, c.path());
  EXPECT_EQ(ReadFile(a.path() / "dataset.json"), ReadFile(b.path() / "dataset.json"));
  EXPECT_NE(ReadFile(a.path() / "dataset.json"), ReadFile(c.path() / "dataset.json"));
  for (const char* name : {"images/view_000.png", "images/view_004.png", "masks/view_002.png"}) {
    EXPECT_EQ(ReadFile(a.path() / name), ReadFile(b.path() / name)) << name;
  }
  EXPECT_NE(ReadFile(a.path() / "images/view_001.png"), ReadFile(c.path() / "images/view_001.png"));
  EXPECT_EQ(ReadFile(a.path() / "masks/view_001.png"), ReadFile(c.path() / "masks/view_001.png"));
}

TEST(RenderDataset, SilhouetteErrorsKeepExactMasks) {
  testing::TempDir tmp;
  Scene scene;
  scene.object = MakeObject("sphere", {});
  const Renderer renderer(scene);
  StationOptions so;
  so.n1 = 1;
  so.n2 = 0;
  RenderDatasetOptions options = SmallOptions();
  options.silhouette_error.grow_px = 2;
  RenderDataset(renderer, PaperStations(so, Eigen::Vector3d(0, 0, 0.05)), options, tmp.path());
  const Dataset read = ReadDataset(tmp.path());
  for (std::size_t i = 0; i < read.views.size(); ++i) {
    const cv::Mat given = ReadViewMask(read, i);
    const cv::Mat exact = ReadMask(tmp.path() / read.views[i].extra.at("mask_true").get<std::string>());
    cv::Mat outside;
    cv::bitwise_and(exact, ~given, outside);
    EXPECT_EQ(cv::countNonZero(outside), 0);  // dilation contains the exact mask
    EXPECT_GT(cv::countNonZero(given), cv::countNonZero(exact) + 20);
  }
}

TEST(SilhouetteErrors, ErodeFlipAndBlobs) {
  cv::Mat mask = cv::Mat::zeros(50, 50, CV_8UC1);
  mask(cv::Rect(10, 10, 20, 20)).setTo(255);
  SilhouetteErrorOptions erode;
  erode.grow_px = -2;
  EXPECT_EQ(cv::countNonZero(ApplySilhouetteErrors(mask, erode, 1)), 16 * 16);
  SilhouetteErrorOptions blobs;
  blobs.spurious_blobs = 3;
  blobs.spurious_blob_radius_px = 2;
  EXPECT_GT(cv::countNonZero(ApplySilhouetteErrors(mask, blobs, 1)), 400);
  SilhouetteErrorOptions flip;
  flip.boundary_flip_probability = 1.0;  // every boundary pixel flips: inner and outer ring
  const cv::Mat flipped = ApplySilhouetteErrors(mask, flip, 1);
  EXPECT_EQ(cv::countNonZero(flipped), 400 - 76 + 84);
}

TEST(RenderDataset, RenderObjectDatasetDescribesTheScene) {
  testing::TempDir tmp;
  ObjectOptions object;
  object.resolution = 16;
  Scene appearance;
  appearance.texture.kind = TextureKind::kChecker;
  const auto summary = RenderObjectDataset("cylinder", object, appearance, {}, std::nullopt, SmallOptions(), tmp.path());
  EXPECT_EQ(summary.views, 13u);
  const Dataset read = ReadDataset(tmp.path());
  const Json& scene = read.extra.at("scene");
  EXPECT_EQ(scene.at("object"), "cylinder");
  EXPECT_NEAR(scene.at("stations").at("r1").get<double>(), 0.4 * std::sin(std::numbers::pi / 4), 1e-12);
  // Default centre: middle of the cylinder's bounding box (height 0.12).
  EXPECT_NEAR(scene.at("center")[2].get<double>(), 0.06, 1e-12);
  EXPECT_EQ(scene.at("texture"), "checker");
}

TEST(FvgRender, WritesThirteenViews) {
  const auto exe = testing::BinDir() / "fvg-render";
  if (!std::filesystem::exists(exe)) GTEST_SKIP() << "fvg-render not built: " << exe;
  testing::TempDir tmp;
  const std::string cmd = exe.string() + " --quiet --object smooth-prism --width 64 --height 48 --fx 80 --out " +
                          (tmp.path() / "out").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const Dataset read = ReadDataset(tmp.path() / "out");
  EXPECT_EQ(read.views.size(), 13u);
  EXPECT_TRUE(std::filesystem::exists(tmp.path() / "out" / "summary.json"));
  const std::string bad = exe.string() + " --quiet --object nothing-here --out " + (tmp.path() / "bad").string() +
                          " 2>/dev/null";
  EXPECT_NE(std::system(bad.c_str()), 0);
}

}  // namespace
}  // namespace fvg
