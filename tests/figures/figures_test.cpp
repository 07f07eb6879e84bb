// Figures: projection lands on the hand-computed pixel, plots and reports are valid files.
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/figures/html_report.h"
#include "fvg/figures/plot.h"
#include "fvg/figures/scene3d.h"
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

std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(Plot, HistogramAndCdfDataAreTheHandCountedFractions) {
  Plot plot("errors", "error (mm)", "fraction");
  // 5 values: 0.1, 0.2, 0.25 in [0, 0.5), 0.7 in [0.5, 1], 3.0 outside (counted in the total).
  plot.AddHistogram("h", {0.1, 0.2, 0.25, 0.7, 3.0}, {0.0, 0.5, 1.0});
  plot.AddCdf("cdf", {3.0, 1.0, 2.0});
  EXPECT_EQ(plot.Csv(),
            "series,x,x_end,y,label\n"
            "h,0,0.5,0.6,\n"
            "h,0.5,1,0.2,\n"
            "cdf,1,,0.333333333,\n"
            "cdf,2,,0.666666667,\n"
            "cdf,3,,1,\n");
}

TEST(Plot, SaveAllWritesPngSvgAndCsvOfTheSameFigure) {
  testing::TempDir dir;
  Plot plot("a \"quoted\" <title>", "x", "y");
  plot.AddScatter("pts, with comma", {0, 1, 2}, {0, 1, 4}, {"a", "b", "c"});
  const SavedFigure saved = plot.SaveAll(dir.path() / "scatter.png", {400, 300});
  EXPECT_EQ(saved.svg, dir.path() / "scatter.svg");
  EXPECT_EQ(saved.csv, dir.path() / "scatter.csv");
  const cv::Mat png = cv::imread(saved.png.string());
  EXPECT_EQ(png.size(), cv::Size(400, 300));
  const std::string svg = ReadText(saved.svg);
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("width=\"400\""), std::string::npos);
  EXPECT_NE(svg.find("height=\"300\""), std::string::npos);
  EXPECT_NE(svg.find("&lt;title&gt;"), std::string::npos);  // text escaped
  EXPECT_EQ(svg.find("<title>"), std::string::npos);
  EXPECT_NE(svg.rfind("</svg>"), std::string::npos);
  // Point labels are drawn as text.
  for (const char* label : {">a<", ">b<", ">c<"}) EXPECT_NE(svg.find(label), std::string::npos) << label;
  EXPECT_EQ(ReadText(saved.csv),
            "series,x,x_end,y,label\n\"pts, with comma\",0,,0,a\n\"pts, with comma\",1,,1,b\n"
            "\"pts, with comma\",2,,4,c\n");
}

TEST(Plot, LegendCoversNoData) {
  // A rising line leaves the upper-left corner free: the legend goes inside the axes.
  Plot corner("", "x", "y");
  corner.AddLine("rising", {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10});
  corner.AddLine("rising too", {0, 1.1, 2.1, 3.1, 4.1, 5.1, 6.1, 7.1, 8.1, 9.1, 10.1});
  cv::Rect area, legend;
  corner.LayoutFor({600, 400}, &area, &legend);
  ASSERT_GT(legend.area(), 0);
  EXPECT_EQ(legend & area, legend);
  // Markers on a dense grid over the whole range leave no free place: the legend goes outside.
  Plot full("", "x", "y");
  std::vector<double> xs, ys;
  for (int i = 0; i <= 40; ++i)
    for (int j = 0; j <= 40; ++j) {
      xs.push_back(i);
      ys.push_back(j);
    }
  full.AddScatter("grid", xs, ys);
  full.AddScatter("other", {0}, {0});
  full.LayoutFor({600, 400}, &area, &legend);
  ASSERT_GT(legend.area(), 0);
  EXPECT_EQ((legend & area).area(), 0);
}

TEST(Plot, LogTicksAreDecades) {
  EXPECT_EQ(LogTicks(1.0, 1000.0), (std::vector<double>{1, 10, 100, 1000}));
  const auto edges = UniformBinEdges(0.0, 1.0, 4);
  EXPECT_EQ(edges, (std::vector<double>{0, 0.25, 0.5, 0.75, 1.0}));
}

TEST(Scene3D, LayersKeepTheirGeometryAndBigMeshesAreDecimated) {
  TriangleMesh quad;
  quad.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  quad.faces = {{0, 1, 2}, {0, 2, 3}};
  Scene3D scene("s");
  scene.AddMesh("quad", quad);
  scene.AddMarkers("m", {{0.5, 0.5, 1}}, 0.1, {}, {"label"});
  const Json j = scene.ToJson();
  ASSERT_EQ(j["layers"].size(), 2u);
  EXPECT_EQ(j["layers"][0]["kind"], "mesh");
  EXPECT_EQ(j["layers"][0]["faces"], 2);
  EXPECT_EQ(j["layers"][0]["n"], 4);
  // Quantisation origin and step: the bounding box over 65535 steps.
  EXPECT_DOUBLE_EQ(j["layers"][0]["q"][3].get<double>(), 1.0 / 65535.0);
  EXPECT_EQ(j["layers"][1]["labels"][0], "label");

  // A 100 x 100 grid of squares (20000 faces) fits a budget of 2000 after decimation, and keeps
  // its extent (the clusters' means stay inside the unit square and span most of it).
  TriangleMesh grid;
  const int n = 100;
  for (int y = 0; y <= n; ++y)
    for (int x = 0; x <= n; ++x) grid.vertices.emplace_back(x / double(n), y / double(n), 0);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const int a = y * (n + 1) + x;
      grid.faces.push_back({a, a + 1, a + n + 2});
      grid.faces.push_back({a, a + n + 2, a + n + 1});
    }
  const TriangleMesh small = DecimateForDisplay(grid, 2000);
  EXPECT_LE(small.faces.size(), 2000u);
  EXPECT_GT(small.faces.size(), 500u);
  EXPECT_NEAR(small.SurfaceArea(), 1.0, 0.15);
  EXPECT_EQ(DecimateForDisplay(quad, 2000).faces.size(), 2u);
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
