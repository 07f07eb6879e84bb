// The banded construction of the hull test's per-view fields (libs/recon/src/signed_field.h)
// against independent truth: the integer distance transform against brute force, and every
// field the hull test reads against the dense reference (OpenCV's distance transforms over the
// whole image, VisualHullTestOptions::dense_fields) on masks that touch the border, hold
// several blobs and holes, are empty or full, under every outside-image policy and both
// boundaries.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "analytic_scene.h"
#include "hull_internal.h"
#include "signed_field.h"

namespace fvg {
namespace {

// The smallest squared distance from pixel (x, y) to a non-zero pixel of `feature`; -1 when
// there is none.
long BruteForceSquaredDistance(const cv::Mat& feature, int x, int y) {
  long best = -1;
  for (int yy = 0; yy < feature.rows; ++yy)
    for (int xx = 0; xx < feature.cols; ++xx)
      if (feature.at<std::uint8_t>(yy, xx)) {
        const long s = static_cast<long>(x - xx) * (x - xx) + static_cast<long>(y - yy) * (y - yy);
        if (best < 0 || s < best) best = s;
      }
  return best;
}

TEST(SignedField, SquaredDistanceTransformMatchesBruteForce) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 6; ++trial) {
    const int w = 30 + static_cast<int>(rng() % 50), h = 20 + static_cast<int>(rng() % 40);
    cv::Mat feature(h, w, CV_8UC1, cv::Scalar(0));
    const int blobs = trial == 0 ? 1 : static_cast<int>(rng() % 8);  // trial 0: a single pixel
    if (trial == 0) feature.at<std::uint8_t>(h / 2, w / 3) = 1;
    for (int k = 0; k < blobs && trial > 0; ++k)
      cv::circle(feature, cv::Point(static_cast<int>(rng() % w), static_cast<int>(rng() % h)),
                 static_cast<int>(rng() % 5), cv::Scalar(1), -1);
    cv::Mat d2;
    recon_detail::SquaredDistanceTransform(feature, &d2);
    const bool none = cv::countNonZero(feature) == 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const long best = BruteForceSquaredDistance(feature, x, y);
        if (none) {
          ASSERT_GE(d2.at<int>(y, x), (w + h) * (w + h));
        } else {
          ASSERT_EQ(d2.at<int>(y, x), best) << "trial " << trial << " pixel " << x << " " << y;
        }
      }
  }
}

// With a cap: exact up to the cap, beyond it some value above cap^2 (brute force again, on
// random masks and a disc, caps from 0 to beyond the grid).
TEST(SignedField, CappedDistanceTransformIsExactUpToTheCap) {
  std::mt19937 rng(23);
  for (int trial = 0; trial < 8; ++trial) {
    const int w = 40 + static_cast<int>(rng() % 60), h = 30 + static_cast<int>(rng() % 50);
    cv::Mat feature(h, w, CV_8UC1, cv::Scalar(0));
    if (trial == 0) {
      cv::circle(feature, cv::Point(w / 2, h / 2), 9, cv::Scalar(1), -1);
    } else if (trial > 1) {  // trial 1: no feature pixel
      const int blobs = 1 + static_cast<int>(rng() % 6);
      for (int k = 0; k < blobs; ++k)
        cv::circle(feature, cv::Point(static_cast<int>(rng() % w), static_cast<int>(rng() % h)),
                   static_cast<int>(rng() % 6), cv::Scalar(1), -1);
    }
    const int cap = std::vector<int>{0, 1, 3, 7, 12, 32, 200, 5}[trial];
    cv::Mat d2;
    recon_detail::SquaredDistanceTransform(feature, &d2, cap);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const long best = BruteForceSquaredDistance(feature, x, y);
        if (best >= 0 && best <= static_cast<long>(cap) * cap) {
          ASSERT_EQ(d2.at<int>(y, x), best) << "trial " << trial << " cap " << cap << " pixel " << x << " " << y;
        } else {
          ASSERT_GT(d2.at<int>(y, x), cap * cap) << "trial " << trial << " cap " << cap << " pixel " << x << " " << y;
        }
      }
  }
}

// A view 160 x 120 looking down at the origin; the masks are drawn in its image.
Camera TestCamera() {
  Camera c;
  c.intrinsics.width = 160;
  c.intrinsics.height = 120;
  c.intrinsics.fx = c.intrinsics.fy = 150;
  c.intrinsics.cx = 79.5;
  c.intrinsics.cy = 59.5;
  c.cam_from_world.translation = Eigen::Vector3d(0, 0, 0.5);
  return c;
}

std::vector<std::pair<std::string, cv::Mat>> TestMasks() {
  std::vector<std::pair<std::string, cv::Mat>> masks;
  cv::Mat m(120, 160, CV_8UC1, cv::Scalar(0));
  cv::ellipse(m, cv::Point(80, 60), cv::Size(30, 20), 20, 0, 360, cv::Scalar(255), -1);
  masks.emplace_back("ellipse", m.clone());
  cv::circle(m, cv::Point(80, 60), 6, cv::Scalar(0), -1);  // a hole
  cv::rectangle(m, cv::Rect(120, 10, 25, 6), cv::Scalar(255), -1);
  masks.emplace_back("blobs and a hole", m.clone());
  cv::Mat border(120, 160, CV_8UC1, cv::Scalar(0));
  cv::circle(border, cv::Point(5, 100), 40, cv::Scalar(255), -1);  // cut by the left and bottom edges
  cv::rectangle(border, cv::Rect(100, 0, 60, 8), cv::Scalar(255), -1);  // the top-right corner
  masks.emplace_back("touching the border", border);
  masks.emplace_back("empty", cv::Mat(120, 160, CV_8UC1, cv::Scalar(0)));
  masks.emplace_back("full", cv::Mat(120, 160, CV_8UC1, cv::Scalar(255)));
  cv::Mat big(120, 160, CV_8UC1, cv::Scalar(255));
  cv::circle(big, cv::Point(40, 30), 8, cv::Scalar(0), -1);  // background only in a hole
  masks.emplace_back("background in a hole only", big);
  cv::Mat coverage(120, 160, CV_8UC1, cv::Scalar(0));
  cv::circle(coverage, cv::Point(70, 55), 25, cv::Scalar(255), -1, cv::LINE_AA);
  masks.emplace_back("coverage", coverage);
  return masks;
}

TEST(SignedField, BandedFieldsMatchTheDenseReference) {
  for (const auto& [name, mask] : TestMasks())
    for (const OutsideImagePolicy policy :
         {OutsideImagePolicy::kIgnoreView, OutsideImagePolicy::kInside, OutsideImagePolicy::kOutside})
      for (const auto& [boundary, sigma] : {std::pair{SilhouetteBoundary::kSubpixel, 0.7},
                                            std::pair{SilhouetteBoundary::kSubpixel, 3.0},
                                            std::pair{SilhouetteBoundary::kPixel, 0.7}}) {
        VisualHullTestOptions o;
        o.boundary_sigma_px = sigma;
        o.outside_image = policy;
        o.boundary = boundary;
        o.mask_is_coverage = name == "coverage";
        VisualHullTestOptions dense_options = o;
        dense_options.dense_fields = true;
        const VisualHullTest banded({TestCamera()}, {mask}, o);
        const VisualHullTest dense({TestCamera()}, {mask}, dense_options);
        const HullView& b = HullAccess::Get(banded).views[0];
        const HullView& d = HullAccess::Get(dense).views[0];
        const std::string what =
            name + ", " + ToString(policy) + ", " + ToString(boundary) + ", sigma " + std::to_string(sigma);
        // (The banded field lives in the hull test's arena, the dense one in phi_q.)
        ASSERT_EQ(b.phi_stride, d.phi_stride) << what;
        const std::size_t count = static_cast<std::size_t>(d.phi_stride) * (d.height + 2);
        ASSERT_EQ(d.phi_q.size(), count) << what;
        const std::int16_t* bq = b.phi_data;
        const std::int16_t* dq = d.phi_data;
        // The fixed-point field: the same within the band, a smaller lower bound beyond.
        for (std::size_t i = 0; i < count; ++i) {
          if (dq[i] <= 16 * recon_detail::kFieldBandPx - 8) {
            ASSERT_EQ(bq[i], dq[i]) << what << " element " << i;
          } else {
            ASSERT_LE(bq[i], dq[i]) << what << " element " << i;
            ASSERT_GE(bq[i], 16 * recon_detail::kFieldBandPx - 8) << what << " element " << i;
          }
        }
        // 1-Lipschitz between neighbours (what the margins and safe steps rely on), in 1/16 px.
        const int stride = b.phi_stride;
        for (std::size_t i = 0; i + stride + 1 < count; ++i) {
          if ((i + 1) % stride != 0) { ASSERT_LE(std::abs(bq[i] - bq[i + 1]), 17) << what; }
          ASSERT_LE(std::abs(bq[i] - bq[i + stride]), 17) << what;
        }
        EXPECT_EQ(b.margin_out, d.margin_out) << what;
        EXPECT_EQ(b.margin_in, d.margin_in) << what;
        EXPECT_EQ(b.contour_x, d.contour_x) << what;
        EXPECT_EQ(b.contour_y, d.contour_y) << what;
        EXPECT_EQ(b.edge_px, d.edge_px) << what;
        EXPECT_EQ(b.boundary_px, d.boundary_px) << what;
        EXPECT_EQ(b.background_boundary_px, d.background_boundary_px) << what;
        int outside_set_differs = 0;
        for (int y = 0; y < mask.rows; ++y)
          for (int x = 0; x < mask.cols; ++x) outside_set_differs += b.InOutsideSet(x, y) != d.InOutsideSet(x, y);
        EXPECT_EQ(outside_set_differs, 0) << what;
        // The float field is the exact one in both.
        EXPECT_EQ(cv::countNonZero(banded.SignedDistanceField(0) != dense.SignedDistanceField(0)), 0) << what;
        // Built without an arena (what a view gets when the hull test's arena is full), the
        // banded tables are the same.
        if (name != "coverage") {
          HullView own;
          own.width = mask.cols;
          own.height = mask.rows;
          const cv::Mat binary = mask > 0;
          recon_detail::BuildFieldsBanded(own, binary, binary, policy == OutsideImagePolicy::kOutside ? 0 : 255,
                                          boundary == SilhouetteBoundary::kSubpixel, sigma);
          ASSERT_EQ(own.arena, nullptr);
          ASSERT_EQ(own.phi_q.size(), count) << what;
          for (std::size_t i = 0; i < count; ++i) ASSERT_EQ(own.phi_data[i], bq[i]) << what << " element " << i;
          EXPECT_EQ(own.margin_out, b.margin_out) << what;
          EXPECT_EQ(own.contour_x, b.contour_x) << what;
          EXPECT_EQ(own.boundary_px, b.boundary_px) << what;
          ASSERT_EQ(own.blurred_patches.size(), b.blurred_patches.size()) << what;
          for (std::size_t k = 0; k < own.blurred_patches.size(); ++k) {
            const HullView::BlurredPatch& p = own.blurred_patches[k];
            const HullView::BlurredPatch& q = b.blurred_patches[k];
            ASSERT_TRUE(p.x0 == q.x0 && p.y0 == q.y0 && p.x1 == q.x1 && p.y1 == q.y1) << what;
            for (int y = 0; y < p.y1 - p.y0; ++y)
              for (int x = 0; x < p.x1 - p.x0; ++x)
                ASSERT_EQ(p.data[y * p.stride + x], q.data[y * q.stride + x]) << what;
          }
          ASSERT_EQ(own.outside_set_box, b.outside_set_box) << what;
          if (!b.outside_set.empty()) {
            EXPECT_EQ(cv::countNonZero(own.outside_set != b.outside_set), 0) << what;
          }
        }
        // Every image point is classified alike (the blurred mask where it is read).
        std::mt19937 rng(5);
        std::uniform_real_distribution<double> u(-0.5, 159.5), v(-0.5, 119.5);
        for (int k = 0; k < 20000; ++k) {
          const Eigen::Vector2d px(u(rng), v(rng));
          const Eigen::Vector3d world = TestCamera().ViewingRay(px).origin + 0.5 * TestCamera().ViewingRay(px).direction;
          ASSERT_EQ(banded.TestView(0, world), dense.TestView(0, world)) << what << " at " << px.transpose();
        }
      }
}

}  // namespace
}  // namespace fvg
