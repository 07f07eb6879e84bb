// fvg-run's report.html (RunPipeline with an output folder, the analytic sphere of radius 0.05 at
// (0, 0, 0.05), small images) in headless chromium: it loads with no console message or uncaught
// error, its 3D view draws at least every face of surface_mesh.ply (read back from the folder)
// and shows the surface and the red contact markers; the accuracy section is on the page.
#include <gtest/gtest.h>

#include "fvg/io/mesh_io.h"
#include "fvg/pipeline/pipeline.h"
#include "fvg/sim/render_dataset.h"
#include "fvg_test.h"
#include "headless_browser.h"

namespace fvg {
namespace {

TEST(RunReportBrowser, ThreeDViewShowsTheSurfaceAndContacts) {
  const std::filesystem::path chromium = testing::ChromiumPath();
  if (chromium.empty()) GTEST_SKIP() << "chromium not found (Debian package chromium, or set FVG_CHROMIUM)";
  testing::TempDir tmp;
  PipelineOptions options;
  options.object = "sphere";
  options.intrinsics = DefaultIntrinsics(240, 180, 300.0);
  options.method_options["ns"] = 1500;
  options.mode = ExecutionMode::kLockStep;
  options.figures = false;
  options.progress = false;
  options.out_dir = tmp.path() / "run";
  const PipelineResult result = RunPipeline(options);
  ASSERT_EQ(result.run.planner.grasp.contacts.size(), 3u);

  const TriangleMesh mesh = ReadMesh(options.out_dir / "surface_mesh.ply");
  ASSERT_GT(mesh.faces.size(), 1000u);
  ASSERT_LE(mesh.faces.size(), 20000u);  // within the view's budget: drawn undecimated
  // Every vertex on the sphere's surface (within the visual hull's bulge at ns = 1500).
  for (const auto& v : mesh.vertices) {
    const double r = (v - Eigen::Vector3d(0, 0, 0.05)).norm();
    EXPECT_GT(r, 0.05 * 0.97);
    EXPECT_LT(r, 0.05 * 1.15);
  }

  const testing::BrowserPage page =
      testing::OpenInHeadlessChromium(chromium, options.out_dir / "report.html", tmp.path() / "browser", 1200, 1800);
  const auto view = testing::CheckReportPage(page, "fvg-viewer-0");
  ASSERT_FALSE(view.empty());
  EXPECT_GE(std::stoul(view.at("data-triangles")), mesh.faces.size());  // surface + markers + arrow heads
  EXPECT_GT(std::stoul(view.at("data-lines")), 0u);                      // trajectories, arrow shafts
  // The simulated sphere's mesh is the ground truth: the page has the accuracy section.
  ASSERT_TRUE(result.accuracy.has_value());
  EXPECT_NE(page.dom.find("Accuracy against the ground truth"), std::string::npos);

  int x = 0, y = 0, w = 0, h = 0;
  ASSERT_EQ(std::sscanf(view.at("data-rect").c_str(), "%d,%d,%d,%d", &x, &y, &w, &h), 4);
  ASSERT_LE(y + h, page.screenshot.rows) << "the canvas is below the window";
  const cv::Mat canvas = page.screenshot(cv::Rect(x, y, w, h));
  int grey = 0, red = 0;
  for (int r = 0; r < canvas.rows; ++r)
    for (int c = 0; c < canvas.cols; ++c) {
      const cv::Vec3b p = canvas.at<cv::Vec3b>(r, c);
      const int spread = std::max({p[0], p[1], p[2]}) - std::min({p[0], p[1], p[2]});
      if (spread < 12 && p[1] < 235) ++grey;                          // the shaded grey surface
      if (p[2] > p[1] + 60 && p[2] > p[0] + 60) ++red;                // contact markers
    }
  EXPECT_GT(grey, canvas.total() / 20) << "surface pixels";
  EXPECT_GT(red, 30) << "contact marker pixels";
}

}  // namespace
}  // namespace fvg
