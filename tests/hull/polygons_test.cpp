// PolygonsFromMask on masks whose contours run close together (thin background strips, narrow
// necks, diagonal pinch points): the simplified polygons of one view must never cross or touch
// each other (the exact hull's cone faces would meet inside the view's own region), and the
// region keeps the mask's shape. Checked by brute force over all edge pairs with CGAL's exact
// orientation predicate, independently of the library's construction.
#include <gtest/gtest.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "fvg/hull/polygons.h"
#include "synthetic_views.h"

namespace fvg {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

struct Segment {
  Eigen::Vector2d a, b;
  std::size_t polygon, index;
};

int Orientation(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  // Exact on the input doubles (filtered predicate), whatever the coordinates are.
  return static_cast<int>(CGAL::orientation(Kernel::Point_2(a.x(), a.y()), Kernel::Point_2(b.x(), b.y()),
                                            Kernel::Point_2(c.x(), c.y())));
}

bool OnSegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& q) {
  return std::min(a.x(), b.x()) <= q.x() && q.x() <= std::max(a.x(), b.x()) && std::min(a.y(), b.y()) <= q.y() &&
         q.y() <= std::max(a.y(), b.y());
}

// Pairs of non-adjacent edges that cross or touch, over all polygons of the view.
int CountCrossingsOrTouches(const ViewPolygons& view) {
  std::vector<Segment> segments;
  for (std::size_t p = 0; p < view.polygons.size(); ++p) {
    const auto& pts = view.polygons[p].points;
    for (std::size_t i = 0; i < pts.size(); ++i) segments.push_back({pts[i], pts[(i + 1) % pts.size()], p, i});
  }
  int count = 0;
  for (std::size_t i = 0; i < segments.size(); ++i)
    for (std::size_t j = i + 1; j < segments.size(); ++j) {
      const Segment& e = segments[i];
      const Segment& f = segments[j];
      if (e.polygon == f.polygon) {
        const std::size_t n = view.polygons[e.polygon].points.size();
        if ((e.index + 1) % n == f.index || (f.index + 1) % n == e.index) continue;  // share a vertex
      }
      const int o1 = Orientation(e.a, e.b, f.a), o2 = Orientation(e.a, e.b, f.b);
      const int o3 = Orientation(f.a, f.b, e.a), o4 = Orientation(f.a, f.b, e.b);
      const bool cross = o1 * o2 < 0 && o3 * o4 < 0;
      const bool touch = (o1 == 0 && OnSegment(e.a, e.b, f.a)) || (o2 == 0 && OnSegment(e.a, e.b, f.b)) ||
                         (o3 == 0 && OnSegment(f.a, f.b, e.a)) || (o4 == 0 && OnSegment(f.a, f.b, e.b));
      count += cross || touch;
    }
  return count;
}

double RegionArea(const ViewPolygons& view) {
  double area = 0;
  for (const HullPolygon& p : view.polygons) area += SignedArea(p.points);  // holes are negative
  return area;
}

double Perimeter(const ViewPolygons& view) {
  double perimeter = 0;
  for (const HullPolygon& p : view.polygons)
    for (std::size_t i = 0; i < p.points.size(); ++i) perimeter += (p.points[(i + 1) % p.points.size()] - p.points[i]).norm();
  return perimeter;
}

// Even-odd test of an image point against the view's polygons (and `inverted`).
bool RegionContains(const ViewPolygons& view, const Eigen::Vector2d& q) {
  bool odd = false;
  for (const HullPolygon& poly : view.polygons) {
    const std::size_t n = poly.points.size();
    for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
      const Eigen::Vector2d& a = poly.points[i];
      const Eigen::Vector2d& b = poly.points[j];
      if ((a.y() > q.y()) != (b.y() > q.y()) && q.x() < (b.x() - a.x()) * (q.y() - a.y()) / (b.y() - a.y()) + a.x())
        odd = !odd;
    }
  }
  return odd != view.inverted;
}

Camera ImageCamera(int width, int height) {
  return testing::MakeCamera(Eigen::Vector3d(0, 0, 0.5), Eigen::Vector3d::Zero(), width, height, 300.0,
                             Eigen::Vector3d::UnitY());
}

// Blurred noise thresholded near its median: many blobs with one-pixel necks and gaps and
// diagonal pinch points.
cv::Mat NoiseBlobs(int width, int height, std::uint64_t seed, bool clear_border = true) {
  cv::Mat noise(height, width, CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0.0, 1.0);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 2.0);
  cv::Mat mask = noise > 0.5;
  if (clear_border) {  // keep every blob inside the image (outside policy: contours only)
    mask.row(0).setTo(0);
    mask.row(height - 1).setTo(0);
    mask.col(0).setTo(0);
    mask.col(width - 1).setTo(0);
  }
  return mask;
}

TEST(SilhouettePolygons, SimplifiedContoursNeverCrossOrTouch) {
  const int width = 160, height = 120;
  const Camera camera = ImageCamera(width, height);
  SilhouettePolygonOptions options;
  options.outside_image = OutsideImagePolicy::kOutside;
  int total_edges = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const cv::Mat mask = NoiseBlobs(width, height, seed);
    // Exact lattice vertices (midpoints between pixel centres) and the default perturbation.
    SilhouettePolygonOptions exact = options;
    exact.perturb_px = 0.0;
    const ViewPolygons lattice = PolygonsFromMask(camera, mask, exact);
    EXPECT_EQ(CountCrossingsOrTouches(lattice), 0) << "seed " << seed;
    for (const HullPolygon& p : lattice.polygons)
      for (const Eigen::Vector2d& q : p.points) {
        EXPECT_EQ(std::fmod(q.x() + q.y(), 1.0), 0.5);  // one coordinate integer, one half-integer
      }
    const ViewPolygons view = PolygonsFromMask(camera, mask, options);
    ASSERT_FALSE(view.polygons.empty());
    EXPECT_EQ(CountCrossingsOrTouches(view), 0) << "seed " << seed;
    ASSERT_EQ(view.polygons.size(), lattice.polygons.size());
    for (std::size_t p = 0; p < view.polygons.size(); ++p) {
      ASSERT_EQ(view.polygons[p].points.size(), lattice.polygons[p].points.size());
      for (std::size_t i = 0; i < view.polygons[p].points.size(); ++i)
        EXPECT_LE((view.polygons[p].points[i] - lattice.polygons[p].points[i]).cwiseAbs().maxCoeff(), options.perturb_px);
    }
    // The region keeps the mask's area: the pixel squares' outline and the polygons are both
    // within 0.5 + 0.354 px (simplify_px + half a pixel diagonal) of the iso-0.5 outline.
    EXPECT_NEAR(RegionArea(view), cv::countNonZero(mask), 0.854 * Perimeter(view)) << "seed " << seed;
    total_edges += static_cast<int>(view.NumEdges());
  }
  EXPECT_GT(total_edges, 200);
}

TEST(SilhouettePolygons, DistortedContoursNeverCrossOrTouch) {
  // Undistortion moves the vertices off the pixel lattice: still simple and disjoint.
  const int width = 160, height = 120;
  Camera camera = ImageCamera(width, height);
  camera.intrinsics.distortion = {-0.25, 0.08, 0.002, -0.001};
  for (const OutsideImagePolicy policy : {OutsideImagePolicy::kOutside, OutsideImagePolicy::kInside}) {
    SilhouettePolygonOptions options;
    options.outside_image = policy;
    const ViewPolygons view = PolygonsFromMask(camera, NoiseBlobs(width, height, 7, false), options);
    ASSERT_FALSE(view.polygons.empty());
    EXPECT_EQ(CountCrossingsOrTouches(view), 0);
  }
}

TEST(SilhouettePolygons, ParallelBarsOnePixelApartStaySeparate) {
  // Two long bars at a shallow angle with a one-pixel background strip between them: their
  // staircase outlines are simplified toward the same straight line.
  const int width = 200, height = 80;
  cv::Mat mask = cv::Mat::zeros(height, width, CV_8UC1);
  for (int x = 10; x < 190; ++x) {
    const int y = 20 + static_cast<int>(std::floor(x * 0.13));
    mask.at<std::uint8_t>(y, x) = 255;
    mask.at<std::uint8_t>(y + 1, x) = 255;
    mask.at<std::uint8_t>(y + 3, x) = 255;  // y + 2 is the gap
    mask.at<std::uint8_t>(y + 4, x) = 255;
  }
  for (const OutsideImagePolicy policy : {OutsideImagePolicy::kOutside, OutsideImagePolicy::kInside}) {
    SilhouettePolygonOptions options;
    options.outside_image = policy;
    const ViewPolygons view = PolygonsFromMask(ImageCamera(width, height), mask, options);
    EXPECT_EQ(CountCrossingsOrTouches(view), 0);
    // At every step of the staircase the two bars meet diagonally (a saddle cell): the object
    // stays connected there: one outline of the object (an outer polygon, or under `inside` the
    // one hole of the background), and the strip is cut into many pieces.
    int object_outlines = 0;
    for (const HullPolygon& p : view.polygons) object_outlines += p.is_hole == view.inverted;
    EXPECT_EQ(object_outlines, 1) << "policy " << static_cast<int>(policy);
    EXPECT_GT(view.polygons.size(), 10u);
  }
}

TEST(SilhouettePolygons, PixelCentresKeepTheirSide) {
  // Every pixel centre is at least 0.354 px (half a pixel diagonal) from the iso-0.5 outline;
  // with simplify_px = 0.25 the polygons must classify every centre as the mask does, under
  // both policies, with blobs cut by the image border. Under `inside` the region also goes on
  // beyond the border where the object touches it, and nothing 1 px outside the image is
  // carved next to background.
  const int width = 120, height = 90;
  const Camera camera = ImageCamera(width, height);
  for (std::uint64_t seed = 11; seed <= 13; ++seed) {
    const cv::Mat mask = NoiseBlobs(width, height, seed, /*clear_border=*/false);
    for (const OutsideImagePolicy policy : {OutsideImagePolicy::kOutside, OutsideImagePolicy::kInside}) {
      SilhouettePolygonOptions options;
      options.outside_image = policy;
      options.simplify_px = 0.25;
      const ViewPolygons view = PolygonsFromMask(camera, mask, options);
      EXPECT_EQ(view.inverted, policy != OutsideImagePolicy::kOutside);
      EXPECT_EQ(CountCrossingsOrTouches(view), 0);
      int wrong = 0;
      for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) wrong += RegionContains(view, Eigen::Vector2d(x, y)) != (mask.at<std::uint8_t>(y, x) != 0);
      EXPECT_EQ(wrong, 0) << "seed " << seed << " policy " << static_cast<int>(policy);
      for (int x = 0; x < width; ++x) {
        EXPECT_EQ(RegionContains(view, Eigen::Vector2d(x, -1.0)), view.inverted);
        EXPECT_EQ(RegionContains(view, Eigen::Vector2d(x, height)), view.inverted);
      }
    }
  }
}

TEST(SilhouettePolygons, HolesAreClockwiseAndSmallContoursDropped) {
  // A ring (outer boundary + hole) and a single pixel; the pixel's contour (a diamond of area
  // 0.5 px^2) is dropped by min_area_px. Areas: about one px^2 per pixel of the disc.
  const int width = 80, height = 60;
  cv::Mat mask = cv::Mat::zeros(height, width, CV_8UC1);
  cv::circle(mask, cv::Point(30, 30), 20, cv::Scalar(255), cv::FILLED);
  cv::circle(mask, cv::Point(30, 30), 8, cv::Scalar(0), cv::FILLED);
  mask.at<std::uint8_t>(10, 70) = 255;
  SilhouettePolygonOptions options;
  options.outside_image = OutsideImagePolicy::kOutside;
  const ViewPolygons all = PolygonsFromMask(ImageCamera(width, height), mask, options);
  EXPECT_EQ(all.polygons.size(), 3u);
  options.min_area_px = 1.0;
  const ViewPolygons view = PolygonsFromMask(ImageCamera(width, height), mask, options);
  ASSERT_EQ(view.polygons.size(), 2u);
  for (const HullPolygon& p : view.polygons) {
    const double area = SignedArea(p.points);
    if (p.is_hole) {
      EXPECT_LT(area, 0.0);
      EXPECT_NEAR(-area, M_PI * 8 * 8, 0.06 * M_PI * 8 * 8);  // about one px^2 per hole pixel
    } else {
      EXPECT_GT(area, 0.0);
      EXPECT_NEAR(area, M_PI * 20 * 20, 0.06 * M_PI * 20 * 20);
    }
  }
}

}  // namespace
}  // namespace fvg
