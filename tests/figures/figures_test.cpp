// Figures: projection lands on the hand-computed pixel, plots and reports are valid files.
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/figures/html_report.h"
#include "fvg/figures/plot.h"
#include "fvg/figures/scene_figure.h"
#include "fvg_test.h"

namespace fvg {
namespace {

Camera SimpleCamera() {
  Camera camera;
  camera.intrinsics.width = 64;
  camera.intrinsics.height = 48;
  camera.intrinsics.fx = 100;
  camera.intrinsics.fy = 100;
  camera.intrinsics.cx = 32;
  camera.intrinsics.cy = 24;
  // Camera 1 m above the origin looking straight down (+z_cam = -z_world): x_cam = x_world,
  // y_cam = -y_world, z_cam = 1 - z_world.
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  camera.cam_from_world = Rigid3d(r, Eigen::Vector3d(0, 0, 1));
  return camera;
}

int NonBackgroundPixels(const cv::Mat& image, const cv::Vec3b& background) {
  int count = 0;
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x)
      if (image.at<cv::Vec3b>(y, x) != background) ++count;
  return count;
}

TEST(SceneFigure, ProjectedPointLandsOnExpectedPixel) {
  SceneFigure figure(SimpleCamera());
  // World (0.1, 0.05, 0.5): camera (0.1, -0.05, 0.5) -> u = 100*0.2 + 32 = 52, v = -10 + 24 = 14.
  const Eigen::Vector3d p(0.1, 0.05, 0.5);
  const auto px = figure.Project(p);
  ASSERT_TRUE(px.has_value());
  EXPECT_NEAR(px->x(), 52.0, 1e-9);
  EXPECT_NEAR(px->y(), 14.0, 1e-9);

  figure.SetShowLegend(false);
  figure.AddPoints({p}, cv::Scalar(0, 0, 255), 0);
  const cv::Mat image = figure.Render();
  ASSERT_EQ(image.cols, 64);
  ASSERT_EQ(image.rows, 48);
  EXPECT_EQ(image.at<cv::Vec3b>(14, 52), cv::Vec3b(0, 0, 255));
  // Exactly that pixel and nothing else is drawn.
  EXPECT_EQ(NonBackgroundPixels(image, cv::Vec3b(255, 255, 255)), 1);
}

TEST(SceneFigure, PointBehindCameraIsNotDrawn) {
  SceneFigure figure(SimpleCamera());
  EXPECT_FALSE(figure.Project(Eigen::Vector3d(0, 0, 2)).has_value());
  figure.AddPoints({Eigen::Vector3d(0, 0, 2)}, cv::Scalar(0, 0, 255), 2);
  EXPECT_EQ(figure.primitive_count(), 0u);
}

TEST(SceneFigure, NearerPointCoversFartherOne) {
  SceneFigure figure(SimpleCamera());
  figure.SetShowLegend(false);
  // Both on the optical axis: the one at z = 0.5 (depth 0.5) is nearer than z = 0 (depth 1).
  figure.AddPoints({Eigen::Vector3d(0, 0, 0.5)}, cv::Scalar(255, 0, 0), 3);
  figure.AddPoints({Eigen::Vector3d(0, 0, 0.0)}, cv::Scalar(0, 255, 0), 3);
  const cv::Mat image = figure.Render();
  EXPECT_EQ(image.at<cv::Vec3b>(24, 32), cv::Vec3b(255, 0, 0));
}

TEST(SceneFigure, SegmentCrossingNearPlaneIsClipped) {
  SceneFigure figure(SimpleCamera());
  figure.SetShowLegend(false);
  // From a point in view to a point behind the camera: must draw only the visible part.
  figure.AddSegment(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.0, 0.0, 3.0), cv::Scalar(0, 0, 0), 1);
  const cv::Mat image = figure.Render();
  EXPECT_GT(NonBackgroundPixels(image, cv::Vec3b(255, 255, 255)), 0);
}

TEST(SceneFigure, OrbitCameraLooksAtTarget) {
  const Eigen::Vector3d target(0.1, -0.2, 0.05);
  for (const double elevation : {10.0, 45.0, 89.0, 90.0}) {
    const Camera camera = OrbitCamera(target, 0.1, 30.0, elevation, 320, 240);
    const auto px = SceneFigure(camera).Project(target);
    ASSERT_TRUE(px.has_value()) << elevation;
    EXPECT_NEAR(px->x(), 159.5, 1e-6) << elevation;
    EXPECT_NEAR(px->y(), 119.5, 1e-6) << elevation;
    // A point one radius above the target lands about 0.4 * 240 px above the centre.
    const auto top = SceneFigure(camera).Project(target + Eigen::Vector3d(0, 0, 0.1));
    if (elevation < 45) {
      ASSERT_TRUE(top.has_value());
      EXPECT_LT(top->y(), 119.5 - 0.3 * 96);
    }
  }
}

TEST(SceneFigure, SaveWritesPngWithContent) {
  testing::TempDir dir;
  const Camera view = OrbitCamera(Eigen::Vector3d::Zero(), 0.1, 30, 30, 320, 240);
  SceneFigure figure(view);
  figure.SetTitle("stations");
  figure.AddGroundGrid(Eigen::Vector3d::Zero(), 0.1, 4);
  figure.AddWorldAxes(Eigen::Vector3d::Zero(), 0.05);
  figure.AddMarker(Eigen::Vector3d(0, 0, 0.02), colors::kRed, 5, "c", "centre");
  figure.AddCameraFrustum(OrbitCamera(Eigen::Vector3d::Zero(), 0.03, 0, 60, 64, 48), 0.02,
                          colors::kBlue, "view_001", 0.05, "camera");
  const auto path = dir.path() / "scene.png";
  figure.Save(path);
  const cv::Mat read = cv::imread(path.string());
  ASSERT_FALSE(read.empty());
  EXPECT_EQ(read.cols, 320);
  EXPECT_EQ(read.rows, 240);
  EXPECT_GT(NonBackgroundPixels(read, cv::Vec3b(255, 255, 255)), 500);
}

TEST(Plot, NiceTicksCoverRangeWithRoundSteps) {
  const auto ticks = NiceTicks(0.0, 14.3, 6);
  ASSERT_GE(ticks.size(), 3u);
  EXPECT_DOUBLE_EQ(ticks.front(), 0.0);
  const double step = ticks[1] - ticks[0];
  EXPECT_NEAR(step, 2.0, 1e-12);
  EXPECT_LE(ticks.back(), 14.3);
  EXPECT_GT(ticks.back() + step, 14.3);
  EXPECT_EQ(FormatTick(2.0, 2.0), "2");
  EXPECT_EQ(FormatTick(0.25, 0.05), "0.25");
}

TEST(Plot, LinePlotWritesPngOfRequestedSize) {
  testing::TempDir dir;
  Plot plot("indices over iterations", "iteration", "degrees");
  plot.AddLine("CEI", {20, 15, 11, 9, 8.2, 8.15});
  plot.AddLine("EEGI", {12, 8, 5, 3, 2, 1.8});
  plot.AddHorizontalLine(15, "phi_CEI", colors::kRed);
  const auto path = dir.path() / "indices.png";
  plot.Save(path, 500, 300);
  const cv::Mat read = cv::imread(path.string());
  ASSERT_FALSE(read.empty());
  EXPECT_EQ(read.cols, 500);
  EXPECT_EQ(read.rows, 300);
  // The first series' colour appears inside the plot area.
  const cv::Scalar c = colors::Palette(0);
  const cv::Vec3b want(static_cast<uchar>(c[0]), static_cast<uchar>(c[1]), static_cast<uchar>(c[2]));
  int hits = 0;
  for (int y = 0; y < read.rows; ++y)
    for (int x = 0; x < read.cols; ++x)
      if (read.at<cv::Vec3b>(y, x) == want) ++hits;
  EXPECT_GT(hits, 50);
}

TEST(Plot, ScatterAndBarPlotsRender) {
  Plot scatter("scatter", "x", "y");
  scatter.AddScatter("pts", {0, 1, 2, 3}, {1, 4, 9, 16});
  const cv::Mat a = scatter.Render(300, 200);
  EXPECT_EQ(a.size(), cv::Size(300, 200));
  EXPECT_GT(NonBackgroundPixels(a, cv::Vec3b(255, 255, 255)), 500);

  BarPlot bars("stage times", "", "ms");
  bars.SetCategories({"render", "silhouettes", "reconstruct"});
  bars.AddSeries("lock-step", {12.0, 3.0, 40.0});
  bars.AddSeries("threaded", {12.0, 3.0, 30.0});
  const cv::Mat b = bars.Render(400, 250);
  EXPECT_EQ(b.size(), cv::Size(400, 250));
  // The tallest bar (40 ms) is filled with the palette's first colour somewhere in the right third.
  const cv::Scalar c = colors::Palette(0);
  const cv::Vec3b want(static_cast<uchar>(c[0]), static_cast<uchar>(c[1]), static_cast<uchar>(c[2]));
  int hits = 0;
  for (int y = 0; y < b.rows; ++y)
    for (int x = 2 * b.cols / 3; x < b.cols; ++x)
      if (b.at<cv::Vec3b>(y, x) == want) ++hits;
  EXPECT_GT(hits, 200);
  BarPlot bad;
  bad.SetCategories({"a", "b"});
  bad.AddSeries("s", {1.0});
  EXPECT_THROW(bad.Render(300, 200), Error);
}

TEST(TileImages, LaysOutGrid) {
  std::vector<cv::Mat> tiles(5, cv::Mat(40, 60, CV_8UC3, cv::Scalar(0, 0, 0)));
  const cv::Mat grid = TileImages(tiles, {"a", "b", "c", "d", "e"}, 3, "title");
  EXPECT_GT(grid.cols, 3 * 60);
  EXPECT_LT(grid.cols, 3 * 60 + 40);
  EXPECT_GT(grid.rows, 2 * 40);
}

TEST(HtmlReport, TablesImagesAndEscaping) {
  testing::TempDir dir;
  HtmlReport report("run <1>");
  report.AddSection("Stages");
  report.AddTable(Json::array({{{"stage", "render"}, {"ms", 12.5}}, {{"stage", "plan"}, {"ms", 3}, {"note", "x"}}}),
                  "wall time", true, {"stage"});
  report.AddTable(Json{{"cei_deg", 8.15}, {"contacts", 3}});
  report.AddImage("figures/a.png", "stations");
  EXPECT_THROW(report.AddImage("/abs/a.png"), Error);
  const auto path = dir.path() / "report.html";
  report.Write(path);
  const std::string html = ReadFile(path);
  EXPECT_NE(html.find("<title>run &lt;1&gt;</title>"), std::string::npos);
  EXPECT_NE(html.find("<th>stage</th><th>ms</th><th>note</th>"), std::string::npos);
  EXPECT_NE(html.find("<td>12.5</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>cei_deg</td><td>8.15</td>"), std::string::npos);
  EXPECT_NE(html.find("src=\"figures/a.png\""), std::string::npos);
  EXPECT_NE(html.find("</html>"), std::string::npos);
}

}  // namespace
}  // namespace fvg
