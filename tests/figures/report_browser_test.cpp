// report.html's interactive 3D view in a real browser (Debian's chromium, headless, WebGL by
// SwiftShader): the page loads from file:// with no console message and no uncaught error, and
// the canvas draws what the scene holds. Truth: an analytic sphere seen by the view's documented
// home camera (vertical field of view 35 deg, looking at the centre of the scene's bounding box
// from distance 1.1 r_box / sin(17.5 deg), r_box = half its diagonal) projects to a disc of radius
// (H / 2) tan(asin(R / d)) / tan(17.5 deg) pixels in the middle of a canvas H pixels high.
#include <gtest/gtest.h>

#include <cmath>

#include "fvg/figures/html_report.h"
#include "fvg/figures/scene3d.h"
#include "fvg_test.h"
#include "headless_browser.h"

namespace fvg {
namespace {

// A UV sphere: `segments` around z (a multiple of 4, so the bounding box is the cube of side 2R),
// segments / 2 rings; the poles are single vertices.
TriangleMesh UvSphere(const Eigen::Vector3d& center, double radius, int segments) {
  TriangleMesh mesh;
  const int rings = segments / 2;
  mesh.vertices.push_back(center + Eigen::Vector3d(0, 0, radius));
  for (int r = 1; r < rings; ++r) {
    const double theta = M_PI * r / rings;
    for (int s = 0; s < segments; ++s) {
      const double phi = 2 * M_PI * s / segments;
      mesh.vertices.push_back(center + radius * Eigen::Vector3d(std::sin(theta) * std::cos(phi),
                                                                std::sin(theta) * std::sin(phi), std::cos(theta)));
    }
  }
  mesh.vertices.push_back(center - Eigen::Vector3d(0, 0, radius));
  const int south = static_cast<int>(mesh.vertices.size()) - 1;
  auto ring_vertex = [&](int r, int s) { return 1 + (r - 1) * segments + (s % segments); };
  for (int s = 0; s < segments; ++s) {
    mesh.faces.push_back({0, ring_vertex(1, s), ring_vertex(1, s + 1)});
    mesh.faces.push_back({south, ring_vertex(rings - 1, s + 1), ring_vertex(rings - 1, s)});
  }
  for (int r = 1; r + 1 < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      mesh.faces.push_back({ring_vertex(r, s), ring_vertex(r + 1, s), ring_vertex(r + 1, s + 1)});
      mesh.faces.push_back({ring_vertex(r, s), ring_vertex(r + 1, s + 1), ring_vertex(r, s + 1)});
    }
  return mesh;
}

TEST(ReportBrowser, AnalyticSphereDrawsItsProjectedDisc) {
  const std::filesystem::path chromium = testing::ChromiumPath();
  if (chromium.empty()) GTEST_SKIP() << "chromium not found (Debian package chromium, or set FVG_CHROMIUM)";
  testing::TempDir tmp;
  const Eigen::Vector3d center(0.1, -0.2, 0.3);
  const double radius = 0.05;
  const TriangleMesh sphere = UvSphere(center, radius, 96);
  ASSERT_TRUE(sphere.IsClosed());
  ASSERT_LT(sphere.faces.size(), Scene3DBudget{}.max_mesh_faces);  // drawn as given, not decimated

  Scene3D scene("analytic sphere");
  LayerStyle red;
  red.color = cv::Scalar(40, 40, 220);
  scene.AddMesh("sphere", sphere, red);
  HtmlReport report("browser check");
  const int view_height = 500;
  report.AddViewer3D({scene}, "a sphere of radius 5 cm", view_height);
  report.AddParagraph("text after the view");
  const std::filesystem::path html = tmp.path() / "report.html";
  report.Write(html);
  // Everything is inlined: the page loads nothing else.
  const std::string text = report.Html();
  EXPECT_EQ(text.find("<script src"), std::string::npos);
  EXPECT_NE(text.find("three.js " + ThreeJsVersion()), std::string::npos);

  const testing::BrowserPage page = testing::OpenInHeadlessChromium(chromium, html, tmp.path() / "browser", 1200, 900);
  const auto view = testing::CheckReportPage(page, "fvg-viewer-0");
  ASSERT_FALSE(view.empty());
  EXPECT_EQ(std::stoul(view.at("data-triangles")), sphere.faces.size());

  // The disc in the screenshot: pixels where red dominates (the sphere is red, the canvas white).
  ASSERT_FALSE(page.screenshot.empty());
  int x = 0, y = 0, w = 0, h = 0;
  ASSERT_EQ(std::sscanf(view.at("data-rect").c_str(), "%d,%d,%d,%d", &x, &y, &w, &h), 4);
  EXPECT_EQ(h, view_height);
  ASSERT_LE(x + w, page.screenshot.cols);
  ASSERT_LE(y + h, page.screenshot.rows) << "the canvas is below the window";
  const cv::Mat canvas = page.screenshot(cv::Rect(x, y, w, h));
  double count = 0, sum_x = 0, sum_y = 0;
  for (int r = 0; r < canvas.rows; ++r)
    for (int c = 0; c < canvas.cols; ++c) {
      const cv::Vec3b p = canvas.at<cv::Vec3b>(r, c);
      if (p[2] > p[1] + 40 && p[2] > p[0] + 40) {
        ++count;
        sum_x += c + 0.5;
        sum_y += r + 0.5;
      }
    }
  const double half_fov = 17.5 * M_PI / 180;
  const double box_radius = std::sqrt(3.0) * radius;
  const double distance = box_radius / std::sin(half_fov) * 1.1;
  const double disc_px = (h / 2.0) * std::tan(std::asin(radius / distance)) / std::tan(half_fov);
  ASSERT_GT(count, 0) << "nothing red drawn";
  EXPECT_NEAR(std::sqrt(count / M_PI), disc_px, 0.02 * disc_px) << "disc radius (px)";
  EXPECT_NEAR(sum_x / count, w / 2.0, 1.5);
  EXPECT_NEAR(sum_y / count, h / 2.0, 1.5);
  // Outside the disc the canvas is the white background.
  EXPECT_EQ(canvas.at<cv::Vec3b>(5, 5), cv::Vec3b(255, 255, 255));
}

}  // namespace
}  // namespace fvg
