#include "fvg/recon/visual_hull_test.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "analytic_scene.h"
#include "fvg/core/error.h"

namespace fvg {
namespace {

using testing::MakeSphere;
using testing::PaperStations;
using testing::RasteriseMask;

struct SphereViews {
  testing::Ellipsoid sphere = MakeSphere(Eigen::Vector3d(0.01, -0.02, 0.05), 0.05);
  std::vector<Camera> cameras = PaperStations(Eigen::Vector3d(0, 0, 0.05), 0.5, 200, 160, 250);
  std::vector<cv::Mat> masks;
  std::vector<cv::Mat> coverage;
  SphereViews() {
    for (const auto& c : cameras) masks.push_back(RasteriseMask(c, sphere.AsHit()));
  }
  void MakeCoverage() {
    for (const auto& c : cameras) coverage.push_back(testing::RasteriseCoverage(c, sphere.AsHit()));
  }
};

// Largest |true pixel distance| of a misclassified point near the outline, over all views
// (true distance: angle to the sphere's tangent cone times f).
double WorstMisclassifiedPx(const SphereViews& s, const VisualHullTest& hull) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(-1, 1);
  double worst = 0;
  for (std::size_t v = 0; v < s.cameras.size(); ++v) {
    const Eigen::Vector3d C = s.cameras[v].Center();
    const Eigen::Vector3d axis = (s.sphere.center - C).normalized();
    const double alpha = std::asin(0.05 / (s.sphere.center - C).norm());
    const Eigen::Vector3d e1 = axis.unitOrthogonal(), e2 = axis.cross(e1);
    for (int k = 0; k < 1000; ++k) {
      const double a = M_PI * uni(rng);
      const double delta = uni(rng);
      const double theta = alpha + delta / s.cameras[v].intrinsics.fx;
      const Eigen::Vector3d dir = std::cos(theta) * axis + std::sin(theta) * (std::cos(a) * e1 + std::sin(a) * e2);
      const bool in = hull.TestView(v, C + 0.4 * dir) == ViewTest::kInside;
      if (in != (delta < 0)) worst = std::max(worst, std::abs(delta));
    }
  }
  return worst;
}

TEST(VisualHullTest, SubpixelBoundaryAccuracy) {
  SphereViews s;
  s.MakeCoverage();
  VisualHullTestOptions pixel;
  pixel.boundary = SilhouetteBoundary::kPixel;
  VisualHullTestOptions coverage;
  coverage.mask_is_coverage = true;
  const double binary_nearest = WorstMisclassifiedPx(s, VisualHullTest(s.cameras, s.masks, pixel));
  const double binary_subpixel = WorstMisclassifiedPx(s, VisualHullTest(s.cameras, s.masks));
  const double from_coverage = WorstMisclassifiedPx(s, VisualHullTest(s.cameras, s.coverage, coverage));
  // A binary mask knows a row-aligned outline to +-0.5 px only; coverage masks do much better.
  EXPECT_LT(binary_nearest, 0.75);
  EXPECT_LT(binary_subpixel, 0.5);
  EXPECT_LT(from_coverage, 0.15);
  RecordProperty("binary_nearest_px", std::to_string(binary_nearest));
  RecordProperty("binary_subpixel_px", std::to_string(binary_subpixel));
  RecordProperty("coverage_px", std::to_string(from_coverage));
  std::printf("worst misclassified: nearest %.3f, subpixel %.3f, coverage %.3f px\n", binary_nearest,
              binary_subpixel, from_coverage);
}

TEST(VisualHullTest, InsideAndOutsideOfASphere) {
  SphereViews s;
  VisualHullTest hull(s.cameras, s.masks);
  EXPECT_EQ(hull.NumViews(), 13u);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> uni(-1, 1);
  int checked = 0;
  for (int k = 0; k < 3000; ++k) {
    const Eigen::Vector3d p = s.sphere.center + 0.1 * Eigen::Vector3d(uni(rng), uni(rng), uni(rng));
    const double r = (p - s.sphere.center).norm();
    // Inside the sphere: inside the hull. Far outside the sphere (beyond every cone's reach
    // for these 13 views): outside the hull. In between the hull is larger than the sphere.
    if (r < 0.048) {
      EXPECT_TRUE(hull.Contains(p)) << p.transpose();
      ++checked;
    } else if (r > 0.075) {
      EXPECT_FALSE(hull.Contains(p)) << p.transpose();
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);
}

TEST(VisualHullTest, SubpixelBoundaryAndDistanceMatchTheCircleInTheTopView) {
  SphereViews s;
  VisualHullTest hull(s.cameras, s.masks);
  // In the top view the sphere's outline is a circle around the projected tangent cone's axis.
  const Camera& top = s.cameras[0];
  const Eigen::Vector3d C = top.Center();
  const double D = (s.sphere.center - C).norm();
  const double alpha = std::asin(0.05 / D);
  for (int k = 0; k < 50; ++k) {
    const double a = 2 * M_PI * k / 50;
    // A ray at angle alpha + delta from the cone axis.
    const Eigen::Vector3d axis = (s.sphere.center - C).normalized();
    const Eigen::Vector3d e1 = axis.unitOrthogonal();
    const Eigen::Vector3d e2 = axis.cross(e1);
    const Eigen::Vector3d side = std::cos(a) * e1 + std::sin(a) * e2;
    for (double delta_px : {-4.0, -0.5, 0.5, 4.0}) {
      const double theta = alpha + delta_px / top.intrinsics.fx;
      const Eigen::Vector3d dir = std::cos(theta) * axis + std::sin(theta) * side;
      const Eigen::Vector3d p = C + 0.4 * dir;
      // Near the image centre one pixel is ~1/f radians. The sub-pixel boundary decides half
      // a pixel either side correctly; the distance field is the staircase's (+-0.75).
      EXPECT_EQ(hull.TestView(0, p), delta_px < 0 ? ViewTest::kInside : ViewTest::kOutside)
          << "angle " << a << " delta " << delta_px;
      if (std::abs(delta_px) > 1) { EXPECT_NEAR(hull.SignedDistancePx(0, *top.ProjectWorld(p)), delta_px, 0.75); }
    }
  }
}

TEST(VisualHullTest, SafeStepsNeverEnterTheSilhouette) {
  SphereViews s;
  VisualHullTest hull(s.cameras, s.masks);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(-1, 1);
  int long_steps = 0;
  for (int k = 0; k < 400; ++k) {
    const Eigen::Vector3d p = s.sphere.center + 0.15 * Eigen::Vector3d(uni(rng), uni(rng), uni(rng));
    const Eigen::Vector3d dir = Eigen::Vector3d(uni(rng), uni(rng), uni(rng)).normalized();
    for (std::size_t v = 0; v < hull.NumViews(); ++v) {
      const double step = hull.SafeStep(v, p, dir);
      if (!(step > 0)) continue;
      const double reach = std::min(step, 1.0);
      if (reach > 0.01) ++long_steps;
      for (int j = 0; j <= 200; ++j) {
        const Eigen::Vector3d q = p + reach * j / 200.0 * dir;
        const ViewTest r = hull.TestView(v, q);
        EXPECT_NE(r, ViewTest::kInside) << "view " << v << " sample " << j;
      }
    }
  }
  EXPECT_GT(long_steps, 100);
}

TEST(VisualHullTest, OutsideImagePolicies) {
  SphereViews s;
  // A point that only the top camera fails to see (far to the side, low): outside that image.
  std::vector<Camera> one = {s.cameras[0]};
  std::vector<cv::Mat> mask = {s.masks[0]};
  const Eigen::Vector3d far_side(2.0, 0.0, 0.05);
  ASSERT_FALSE(s.cameras[0].intrinsics.InImage(*s.cameras[0].ProjectWorld(far_side)));
  VisualHullTestOptions o;
  o.outside_image = OutsideImagePolicy::kInside;
  EXPECT_TRUE(VisualHullTest(one, mask, o).Contains(far_side));
  o.outside_image = OutsideImagePolicy::kOutside;
  EXPECT_FALSE(VisualHullTest(one, mask, o).Contains(far_side));
  o.outside_image = OutsideImagePolicy::kIgnoreView;
  EXPECT_FALSE(VisualHullTest(one, mask, o).Contains(far_side));  // seen by no view
  // Behind the camera: outside the cone.
  const Eigen::Vector3d behind = s.cameras[0].Center() + Eigen::Vector3d(0, 0, 0.3);
  EXPECT_EQ(VisualHullTest(one, mask).TestView(0, behind), ViewTest::kBehind);
  EXPECT_FALSE(VisualHullTest(one, mask).Contains(behind));
  EXPECT_EQ(ParseOutsideImagePolicy("ignore"), OutsideImagePolicy::kIgnoreView);
  EXPECT_THROW(ParseOutsideImagePolicy("maybe"), Error);
}

TEST(VisualHullTest, BoundingBallCarvesEverythingOutsideIt) {
  SphereViews s;
  const VisualHullTest plain(s.cameras, s.masks);
  VisualHullTestOptions with_ball;
  with_ball.bounding_ball = VisualHullTestOptions::Ball{Eigen::Vector3d(0, 0, 0.08), 0.04};  // cuts the sphere
  const VisualHullTest cut(s.cameras, s.masks, with_ball);
  const Eigen::Vector3d outside(0.0, 0.0, 0.03), inside(0.0, 0.0, 0.06);  // both inside the object
  EXPECT_TRUE(plain.Contains(outside));
  EXPECT_FALSE(cut.Contains(outside));
  EXPECT_TRUE(cut.Contains(inside));
  EXPECT_FALSE(cut.WithinBounds(outside));
  EXPECT_TRUE(cut.WithinBounds(Eigen::Vector3d(0, 0, 0.0401)));  // just inside the ball
  EXPECT_EQ(cut.CountViewsContaining(outside), plain.CountViewsContaining(outside));  // not a view
  // Safe steps: from 1 cm below the ball straight up, just under 1 cm; a horizontal ray 1 cm
  // below the ball misses it: +inf; moving away: +inf.
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(cut.BoundingBallSafeStep(outside, up), 0.01, 1e-9);
  EXPECT_LE(cut.BoundingBallSafeStep(outside, up), 0.01);
  EXPECT_TRUE(std::isinf(cut.BoundingBallSafeStep(Eigen::Vector3d(-0.1, 0, 0.03), Eigen::Vector3d::UnitX())));
  EXPECT_TRUE(std::isinf(cut.BoundingBallSafeStep(outside, -up)));
  EXPECT_EQ(cut.BoundingBallSafeStep(inside, up), 0.0);
  EXPECT_GE(cut.SafeStepAll(outside, up), cut.BoundingBallSafeStep(outside, up));
  EXPECT_EQ(plain.BoundingBallSafeStep(outside, up), 0.0);
  VisualHullTestOptions bad;
  bad.bounding_ball = VisualHullTestOptions::Ball{Eigen::Vector3d::Zero(), 0.0};
  std::string why;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("bounding_ball"), std::string::npos);
}

TEST(VisualHullTest, SupportPlaneCarvesEverythingBelowIt) {
  SphereViews s;
  VisualHullTestOptions with_plane;
  with_plane.support_plane = Eigen::Vector4d(0, 0, 1, -0.04);  // z >= 0.04 (through the sphere)
  const VisualHullTest plain(s.cameras, s.masks);
  const VisualHullTest cut(s.cameras, s.masks, with_plane);
  const Eigen::Vector3d below(0.01, -0.02, 0.03), above(0.01, -0.02, 0.05);
  EXPECT_TRUE(plain.Contains(below));  // inside the sphere, below the plane
  EXPECT_FALSE(cut.Contains(below));
  EXPECT_TRUE(cut.Contains(above));
  EXPECT_FALSE(cut.AboveSupportPlane(below));
  EXPECT_TRUE(cut.AboveSupportPlane(Eigen::Vector3d(0, 0, 0.04)));  // on the plane counts as above
  // The plane is not a view.
  EXPECT_EQ(cut.CountViewsContaining(below), plain.CountViewsContaining(below));
  // Safe steps: from 1 cm below, straight up, the segment stays below for just under 1 cm; at 60
  // degrees from the vertical for just under 2 cm; going down it never comes up.
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(cut.SupportPlaneSafeStep(below, up), 0.01, 1e-9);
  EXPECT_LE(cut.SupportPlaneSafeStep(below, up), 0.01);
  const Eigen::Vector3d slanted(std::sin(M_PI / 3), 0, std::cos(M_PI / 3));
  EXPECT_NEAR(cut.SupportPlaneSafeStep(below, slanted), 0.02, 1e-9);
  EXPECT_TRUE(std::isinf(cut.SupportPlaneSafeStep(below, -up)));
  EXPECT_EQ(cut.SupportPlaneSafeStep(above, -up), 0.0);
  EXPECT_GE(cut.SafeStepAll(below, up), cut.SupportPlaneSafeStep(below, up));
  EXPECT_EQ(plain.SupportPlaneSafeStep(below, up), 0.0);
  // A plane without a unit normal is refused.
  VisualHullTestOptions bad;
  bad.support_plane = Eigen::Vector4d(0, 0, 2, 0);
  std::string why;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("unit normal"), std::string::npos);
  EXPECT_THROW(VisualHullTest(s.cameras, s.masks, bad), Error);
}

TEST(VisualHullTest, RejectsInconsistentInput) {
  SphereViews s;
  std::vector<cv::Mat> fewer(s.masks.begin(), s.masks.end() - 1);
  EXPECT_THROW(VisualHullTest(s.cameras, fewer), Error);
  std::vector<cv::Mat> wrong = s.masks;
  wrong[3] = cv::Mat(10, 10, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(VisualHullTest(s.cameras, wrong), Error);
  EXPECT_THROW(VisualHullTest({}, {}), Error);
}

TEST(VisualHullTest, DistortedCameraMatchesItsUndistortedTwin) {
  // A mask taken by a distorted camera is resampled into the ideal image: the hull answers
  // like the same camera without distortion looking at the same sphere.
  SphereViews s;
  Camera ideal = s.cameras[2];
  Camera distorted = ideal;
  distorted.intrinsics.distortion = {-0.2, 0.05, 0.0, 0.0, 0.0};
  cv::Mat mask(distorted.intrinsics.height, distorted.intrinsics.width, CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x) {
      const Ray ray = distorted.ViewingRay(Eigen::Vector2d(x, y));
      if (s.sphere.Hit(ray.origin, ray.direction)) mask.at<std::uint8_t>(y, x) = 255;
    }
  VisualHullTest a({distorted}, {mask});
  VisualHullTest b({ideal}, {s.masks[2]});
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(-1, 1);
  int disagree = 0, total = 0;
  for (int k = 0; k < 4000; ++k) {
    const Eigen::Vector3d p = s.sphere.center + 0.08 * Eigen::Vector3d(uni(rng), uni(rng), uni(rng));
    double phi = 0;
    b.TestView(0, p, &phi);
    if (std::abs(phi) < 1.5) continue;  // resampling moves the boundary by up to ~1 px
    ++total;
    disagree += a.Contains(p) != b.Contains(p);
  }
  EXPECT_GT(total, 1000);
  EXPECT_EQ(disagree, 0);
}

}  // namespace
}  // namespace fvg
