// fvg-import on the shared real datasets (skipped without ../shared/datasets). Truth comes from
// the sources themselves, parsed independently here (par file, npz matrices, NeRF JSON and alpha),
// and from published facts (the dino's bounding box from the upstream README).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "fvg/core/camera.h"
#include "fvg/core/json.h"
#include "fvg/import/import.h"
#include "fvg/import/npy.h"
#include "fvg/io/dataset.h"
#include "fvg/io/image_io.h"
#include "fvg_test.h"

namespace fvg {
namespace {

namespace fs = std::filesystem;
using fvg::testing::SharedDatasets;
using fvg::testing::TempDir;

Eigen::Matrix<double, 3, 4> ProjectionOf(const DatasetView& v) {
  return v.camera.K() * v.cam_from_world.Matrix3x4();
}

double RelativeDifference(const Eigen::Matrix<double, 3, 4>& a, const Eigen::Matrix<double, 3, 4>& b) {
  // P is defined up to scale: compare after normalising both to unit Frobenius norm, same sign.
  const Eigen::Matrix<double, 3, 4> na = a / a.norm();
  Eigen::Matrix<double, 3, 4> nb = b / b.norm();
  if ((na - nb).norm() > (na + nb).norm()) nb = -nb;
  return (na - nb).norm();
}

TEST(ImportMiddlebury, DinoBoundingBoxHoldsTheObjectInEveryPhoto) {
  FVG_REQUIRE_SHARED("images/middlebury_dinoSparseRing/dinoSR_par.txt");
  const fs::path input = SharedDatasets() / "images/middlebury_dinoSparseRing";
  TempDir tmp;
  ImportOptions options;
  options.format = ImportFormat::kMiddlebury;
  options.input = input;
  options.out_dir = tmp.path() / "dino";
  options.progress = false;
  const ImportSummary summary = ImportDataset(options);
  EXPECT_EQ(summary.views, 16);
  EXPECT_EQ(summary.views_with_mask, 0);  // no silhouettes shipped

  const Dataset dataset = ReadDataset(options.out_dir);
  ASSERT_EQ(dataset.views.size(), 16u);

  // Published tight bounding box (upstream README), and the importer found the same.
  const Eigen::Vector3d box_min(-0.061897, -0.018874, -0.057845), box_max(0.010897, 0.068227, 0.015495);
  const Json& box = dataset.extra.at("source").at("bounding_box");
  for (int k = 0; k < 3; ++k) {
    EXPECT_DOUBLE_EQ(box.at("min")[k].get<double>(), box_min[k]);
    EXPECT_DOUBLE_EQ(box.at("max")[k].get<double>(), box_max[k]);
  }

  // Independent parse of the par file: P = K [R | t].
  std::ifstream par(input / "dinoSR_par.txt");
  int count = 0;
  par >> count;
  ASSERT_EQ(count, 16);
  for (int i = 0; i < count; ++i) {
    std::string name;
    Eigen::Matrix3d K, R;
    Eigen::Vector3d t;
    par >> name;
    for (int k = 0; k < 9; ++k) par >> K(k / 3, k % 3);
    for (int k = 0; k < 9; ++k) par >> R(k / 3, k % 3);
    for (int k = 0; k < 3; ++k) par >> t(k);
    ASSERT_TRUE(par.good());
    Eigen::Matrix<double, 3, 4> P;
    P << K * R, K * t;
    const DatasetView& view = dataset.views[i];
    EXPECT_EQ(view.name + ".png", name);
    EXPECT_FALSE(dataset.HasMask(i));

    // The decomposition of P reproduces P (K with its full upper triangle).
    Eigen::Matrix3d K_dec;
    Rigid3d pose_dec;
    DecomposeProjectionMatrix(P, &K_dec, &pose_dec);
    Eigen::Matrix<double, 3, 4> P_dec = K_dec * pose_dec.Matrix3x4();
    EXPECT_LT(RelativeDifference(P_dec, P), 1e-9) << name;

    // The imported camera reproduces P as far as the file's R allows: its rows are unit to
    // only ~1.4e-6, and the stored pose is an exact rotation.
    EXPECT_LT(RelativeDifference(ProjectionOf(view), P), 1e-5) << name;
    EXPECT_DOUBLE_EQ(view.camera.fx, K(0, 0));
    EXPECT_DOUBLE_EQ(view.camera.cy, K(1, 2));

    const Camera camera = view.GivenCamera();
    // Every corner of the box is in front of the camera, where P puts it (< 0.01 px). (The
    // corners do NOT all fall inside the 640x480 frames: the box is tight around the dino, which
    // fills the frame, so 35 corners stick out, by up to 79 px, in 13 of the 16 views.)
    std::vector<cv::Point2f> corners_px;
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d corner((c & 1) ? box_max.x() : box_min.x(), (c & 2) ? box_max.y() : box_min.y(),
                                   (c & 4) ? box_max.z() : box_min.z());
      const auto px = camera.ProjectWorld(corner);
      ASSERT_TRUE(px.has_value()) << name << " corner " << c << " behind the camera";
      const Eigen::Vector2d px_file = (P * corner.homogeneous()).hnormalized();
      EXPECT_LT((*px - px_file).norm(), 0.01) << name;
      corners_px.emplace_back(static_cast<float>(px->x()), static_cast<float>(px->y()));
    }
    // The object's silhouette (upstream recipe: grey > 0.19*255, dilate 10 px, erode 7 px;
    // largest blob) lies inside the projected box.
    const cv::Mat grey = ReadImage(dataset.ImagePath(i), /*grayscale=*/true);
    ASSERT_EQ(grey.cols, view.camera.width);
    ASSERT_EQ(grey.rows, view.camera.height);
    cv::Mat bright, silhouette, labels, stats, centroids;
    cv::compare(grey, 0.19 * 255, bright, cv::CMP_GT);
    cv::dilate(bright, silhouette, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(21, 21)));
    cv::erode(silhouette, silhouette, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(15, 15)));
    const int n = cv::connectedComponentsWithStats(silhouette, labels, stats, centroids);
    int largest = 1;
    for (int l = 2; l < n; ++l)
      if (stats.at<int>(l, cv::CC_STAT_AREA) > stats.at<int>(largest, cv::CC_STAT_AREA)) largest = l;
    ASSERT_GT(n, 1) << name << ": no bright object";
    const cv::Mat object = labels == largest;
    std::vector<cv::Point2f> hull_f;
    cv::convexHull(corners_px, hull_f);
    std::vector<cv::Point> hull;
    for (const auto& p : hull_f) hull.emplace_back(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
    cv::Mat box_image = cv::Mat::zeros(grey.size(), CV_8U);
    cv::fillConvexPoly(box_image, hull, 255);
    cv::dilate(box_image, box_image, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(7, 7)));
    const double inside = cv::countNonZero(object & box_image) / static_cast<double>(cv::countNonZero(object));
    EXPECT_GT(inside, 0.99) << name << ": only " << inside << " of the silhouette inside the projected box";
    // The box centre lands on the bright object (after a small dilation of the threshold).
    cv::dilate(bright, bright, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(11, 11)));
    const auto centre = camera.ProjectWorld(0.5 * (box_min + box_max));
    ASSERT_TRUE(centre.has_value());
    const int u = static_cast<int>(std::lround(centre->x())), v = static_cast<int>(std::lround(centre->y()));
    ASSERT_TRUE(u >= 0 && v >= 0 && u < grey.cols && v < grey.rows);
    EXPECT_GT(bright.at<uchar>(v, u), 0) << name << ": box centre at " << centre->transpose() << " is dark";
  }
}

// Fibonacci points on a sphere.
std::vector<Eigen::Vector3d> SpherePoints(const Eigen::Vector3d& center, double radius, int n) {
  std::vector<Eigen::Vector3d> points;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / n, r = std::sqrt(1 - z * z);
    points.push_back(center + radius * Eigen::Vector3d(r * std::cos(golden * i), r * std::sin(golden * i), z));
  }
  return points;
}

TEST(ImportDtu, UnitSphereCoversEveryMaskAndKIsHalved) {
  FVG_REQUIRE_SHARED("images/dtu_scan24/cameras_sphere.npz");
  const fs::path input = SharedDatasets() / "images/dtu_scan24";
  TempDir tmp;
  ImportOptions options;
  options.format = ImportFormat::kDtuNpz;
  options.input = input;
  options.out_dir = tmp.path() / "dtu";
  options.max_views = 3;
  options.progress = false;
  const ImportSummary summary = ImportDataset(options);
  ASSERT_EQ(summary.views, 3);
  EXPECT_EQ(summary.views_with_mask, 3);
  const Dataset dataset = ReadDataset(options.out_dir);
  ASSERT_EQ(dataset.views.size(), 3u);

  const auto arrays = ReadNpz(input / "cameras_sphere.npz");
  const NpyArray& scale_mat = arrays.at("scale_mat_0");
  // The import is in metres (DTU is in mm): x_world_m = 0.001 * scale_mat * x_unit.
  const Eigen::Vector3d centre_m = 0.001 * Eigen::Vector3d(scale_mat.at(0, 3), scale_mat.at(1, 3), scale_mat.at(2, 3));
  const double radius_m = 0.001 * scale_mat.at(0, 0);
  const auto sphere = SpherePoints(centre_m, radius_m, 4000);

  for (std::size_t i = 0; i < dataset.views.size(); ++i) {
    const DatasetView& view = dataset.views[i];
    const Camera camera = view.GivenCamera();
    EXPECT_EQ(view.camera.width, 800);
    EXPECT_EQ(view.camera.height, 600);
    const cv::Mat mask = ReadViewMask(dataset, i);  // also checks the mask is at the image size
    const cv::Mat image = ReadViewImage(dataset, i);
    EXPECT_EQ(mask.size(), image.size());

    // The half-size mask keeps the object's area: a quarter of the full-size mask's pixels.
    const cv::Mat full_mask = ReadMask(input / "mask" / (view.name + ".png"));
    ASSERT_EQ(full_mask.cols, 1600);
    EXPECT_NEAR(cv::countNonZero(mask) * 4.0 / cv::countNonZero(full_mask), 1.0, 0.01) << view.name;

    // world_mat (full resolution, mm) and the imported half-size metric camera agree:
    // pixel centres map as x_half + 0.5 = (x_full + 0.5) / 2.
    const NpyArray& world_mat = arrays.at("world_mat_" + std::to_string(i));
    Eigen::Matrix<double, 3, 4> P;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) P(r, c) = world_mat.at(r, c);
    for (int k = 0; k < 4000; k += 97) {
      const Eigen::Vector2d full = (P * (sphere[k] * 1000.0).homogeneous()).hnormalized();
      const auto half = camera.ProjectWorld(sphere[k]);
      ASSERT_TRUE(half.has_value());
      EXPECT_LT((*half - ((full.array() + 0.5) / 2 - 0.5).matrix()).norm(), 0.02) << view.name;
    }

    // Outline of the projected sphere (an ellipse: the convex hull of projected sample points,
    // grown by 2 px for the sampling); fillConvexPoly clips what lies beyond the canvas.
    const int margin = 8;
    std::vector<cv::Point> projected;
    for (const auto& p : sphere) {
      const auto px = camera.ProjectWorld(p);
      ASSERT_TRUE(px.has_value()) << view.name << ": sphere point behind the camera";
      projected.emplace_back(static_cast<int>(std::lround(px->x())) + margin, static_cast<int>(std::lround(px->y())) + margin);
    }
    std::vector<cv::Point> hull;
    cv::convexHull(projected, hull);
    cv::Mat outline = cv::Mat::zeros(600 + 2 * margin, 800 + 2 * margin, CV_8U);
    cv::fillConvexPoly(outline, hull, 255);
    cv::dilate(outline, outline, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5)));
    const cv::Mat outline_in_image = outline(cv::Rect(margin, margin, 800, 600));
    cv::Mat outside;
    cv::bitwise_and(mask, ~outline_in_image, outside);
    EXPECT_EQ(cv::countNonZero(outside), 0) << view.name << ": mask pixels outside the unit sphere's image";
    EXPECT_GT(cv::countNonZero(mask), 1000) << view.name;
  }
  const Json& source = dataset.extra.at("source");
  EXPECT_EQ(source.at("format"), "dtu-npz");
  EXPECT_NEAR(source.at("unit_sphere_world").at("radius").get<double>(), radius_m, 1e-12);
}

TEST(ImportNerf, AlphaIsTheMaskAndCamerasLookAtTheOrigin) {
  FVG_REQUIRE_SHARED("images/nerf_synthetic_lego/transforms_train.json");
  const fs::path input = SharedDatasets() / "images/nerf_synthetic_lego";
  TempDir tmp;
  ImportOptions options;
  options.format = ImportFormat::kNerf;
  options.input = input;
  options.out_dir = tmp.path() / "lego";
  options.max_views = 3;
  options.progress = false;
  ImportDataset(options);
  const Dataset dataset = ReadDataset(options.out_dir);
  ASSERT_EQ(dataset.views.size(), 3u);

  const Json transforms = ReadJsonFile(input / "transforms_train.json");
  const double angle_x = transforms.at("camera_angle_x").get<double>();
  for (std::size_t i = 0; i < dataset.views.size(); ++i) {
    const DatasetView& view = dataset.views[i];
    const std::string file = transforms.at("frames")[i].at("file_path").get<std::string>() + ".png";
    const cv::Mat rgba = cv::imread((input / file).string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(rgba.channels(), 4);
    EXPECT_EQ(view.camera.width, rgba.cols);
    EXPECT_NEAR(view.camera.fx, 0.5 * rgba.cols / std::tan(0.5 * angle_x), 1e-9);
    EXPECT_NEAR(view.camera.fx, 1111.11, 0.01);

    // The frame's alpha (>= 128) equals the imported mask, pixel for pixel.
    cv::Mat alpha, expected, differ;
    cv::extractChannel(rgba, alpha, 3);
    cv::compare(alpha, 127, expected, cv::CMP_GT);
    const cv::Mat mask = ReadViewMask(dataset, i);
    cv::compare(mask, expected, differ, cv::CMP_NE);
    EXPECT_EQ(cv::countNonZero(differ), 0) << view.name;

    // Camera centre at the transform's translation, on the r ~ 4.03 sphere, looking at the
    // origin: the optical axis passes close to it.
    const Camera camera = view.GivenCamera();
    const Json& m = transforms.at("frames")[i].at("transform_matrix");
    const Eigen::Vector3d centre(m[0][3].get<double>(), m[1][3].get<double>(), m[2][3].get<double>());
    EXPECT_LT((camera.Center() - centre).norm(), 1e-6);
    EXPECT_NEAR(camera.Center().norm(), 4.03, 0.02);
    const Eigen::Vector3d axis = camera.OpticalAxis();
    EXPECT_GT(axis.dot(-camera.Center().normalized()), 0.99);  // looks toward the origin
    const double miss = (camera.Center() - camera.Center().dot(axis) * axis).norm();
    EXPECT_LT(miss, 0.05 * camera.Center().norm());
    // OpenCV axes: the world up (+z, Blender) points up in the image (smaller v), for views
    // well below the zenith (from straight above, up points at the camera).
    const auto origin_px = camera.ProjectWorld(Eigen::Vector3d::Zero());
    const auto up_px = camera.ProjectWorld(Eigen::Vector3d(0, 0, 0.5));
    ASSERT_TRUE(origin_px && up_px);
    const double elevation = std::asin(camera.Center().normalized().z());
    ASSERT_LT(elevation, 60 * M_PI / 180) << "choose frames below 60 degrees of elevation";
    EXPECT_LT(up_px->y(), origin_px->y() - 20);
    // Image "up" (-y of the camera) has a non-negative world z component (no roll in Blender).
    EXPECT_GT((camera.cam_from_world.rotation.conjugate() * Eigen::Vector3d(0, -1, 0)).z(), 0.1);
    // ... and the object (centred at the origin) is where the origin projects.
    const cv::Moments moments = cv::moments(mask, true);
    const Eigen::Vector2d centroid(moments.m10 / moments.m00, moments.m01 / moments.m00);
    EXPECT_LT((centroid - *origin_px).norm(), 100) << view.name;
  }
}

}  // namespace
}  // namespace fvg
