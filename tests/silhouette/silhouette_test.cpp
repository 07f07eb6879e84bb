#include "fvg/silhouette/silhouette.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "fvg/core/error.h"
#include "fvg/io/image_io.h"
#include "fvg_test.h"

namespace fvg {
namespace {

// Dark background, a bright annulus (disk with a real hole) and salt noise specks.
cv::Mat AnnulusImage(cv::Point2d c, double r_out, double r_in, int noise_specks = 30) {
  cv::Mat img(240, 320, CV_8UC3, cv::Scalar(20, 20, 20));
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const double r = std::hypot(x - c.x, y - c.y);
      if (r <= r_out && r >= r_in) img.at<cv::Vec3b>(y, x) = cv::Vec3b(200, 210, 220);
    }
  std::mt19937 rng(5);
  for (int k = 0; k < noise_specks; ++k) {
    const int x = rng() % img.cols, y = rng() % img.rows;
    if (std::hypot(x - c.x, y - c.y) > r_out + 5) img.at<cv::Vec3b>(y, x) = cv::Vec3b(255, 255, 255);
  }
  return img;
}

TEST(Silhouette, OtsuFindsTheBlobItsCentroidAreaAndHole) {
  const cv::Point2d c(150.3, 110.7);
  const Silhouette s = ExtractSilhouette(AnnulusImage(c, 60, 25), SilhouetteOptions{});
  ASSERT_FALSE(s.empty());
  EXPECT_NEAR(s.centroid.x(), c.x, 0.3);
  EXPECT_NEAR(s.centroid.y(), c.y, 0.3);
  EXPECT_NEAR(s.area_px, M_PI * (60 * 60 - 25 * 25), 0.02 * M_PI * (60 * 60 - 25 * 25));
  int outer = 0, holes = 0;
  for (const auto& ct : s.contours) (ct.is_hole ? holes : outer)++;
  EXPECT_EQ(outer, 1);  // the specks are gone (smaller than min_blob_area)
  EXPECT_EQ(holes, 1);  // the real hole is kept
  EXPECT_FALSE(s.touches_border);
  EXPECT_NEAR(s.bbox.width, 121, 2);
  EXPECT_EQ(s.mask.type(), CV_8UC1);
  double max_value;
  cv::minMaxLoc(s.mask, nullptr, &max_value);
  EXPECT_EQ(max_value, 255);
  // Outer contour points lie on the outer circle.
  for (const auto& ct : s.contours)
    for (const auto& p : ct.points)
      EXPECT_NEAR(std::hypot(p.x() - c.x, p.y() - c.y), ct.is_hole ? 25 : 60, 1.5);
}

TEST(Silhouette, FillHolesOnlyWhenAsked) {
  SilhouetteOptions o;
  o.fill_holes = true;
  const Silhouette s = ExtractSilhouette(AnnulusImage({160, 120}, 60, 25), o);
  EXPECT_NEAR(s.area_px, M_PI * 60 * 60, 0.02 * M_PI * 60 * 60);
  for (const auto& ct : s.contours) EXPECT_FALSE(ct.is_hole);
}

TEST(Silhouette, FixedThresholdInvertAndColourKey) {
  // Dark object on a bright background: fixed threshold with invert.
  cv::Mat img(100, 100, CV_8UC1, cv::Scalar(230));
  cv::rectangle(img, cv::Rect(20, 30, 40, 20), cv::Scalar(10), cv::FILLED);
  SilhouetteOptions o;
  o.threshold_mode = ThresholdMode::kFixed;
  o.threshold = 128;
  o.invert = true;
  Silhouette s = ExtractSilhouette(img, o);
  EXPECT_EQ(s.area_px, 800);
  EXPECT_NEAR(s.centroid.x(), 39.5, 1e-9);
  EXPECT_NEAR(s.centroid.y(), 39.5, 1e-9);
  // Green screen.
  cv::Mat green(100, 100, CV_8UC3, cv::Scalar(0, 255, 0));
  cv::circle(green, cv::Point(50, 50), 20, cv::Scalar(40, 40, 200), cv::FILLED);
  SilhouetteOptions k;
  k.threshold_mode = ThresholdMode::kColourKey;
  s = ExtractSilhouette(green, k);
  EXPECT_NEAR(s.area_px, M_PI * 400, 40);
  EXPECT_EQ(ParseThresholdMode("color-key"), ThresholdMode::kColourKey);
  EXPECT_THROW(ParseThresholdMode("magic"), Error);
}

TEST(Silhouette, DilateThenErodeClosesGaps) {
  // Two bars separated by a 3-pixel gap become one blob after dilate 3 / erode 3.
  cv::Mat img(60, 100, CV_8UC1, cv::Scalar(0));
  cv::rectangle(img, cv::Rect(10, 10, 30, 40), cv::Scalar(255), cv::FILLED);
  cv::rectangle(img, cv::Rect(43, 10, 30, 40), cv::Scalar(255), cv::FILLED);
  SilhouetteOptions o;
  o.threshold_mode = ThresholdMode::kFixed;
  o.threshold = 128;
  o.keep_largest_blob = true;
  EXPECT_EQ(ExtractSilhouette(img, o).area_px, 1200);  // only one bar (the largest/first)
  o.dilate_iterations = 3;
  o.erode_iterations = 3;
  const Silhouette closed = ExtractSilhouette(img, o);
  EXPECT_GE(closed.area_px, 2400 + 3 * 40 - 60);  // both bars and the bridged gap
}

TEST(Silhouette, EmptyImageGivesEmptySilhouetteAndBadOptionsThrow) {
  const cv::Mat black(50, 50, CV_8UC1, cv::Scalar(0));
  SilhouetteOptions o;
  o.threshold_mode = ThresholdMode::kFixed;
  EXPECT_TRUE(ExtractSilhouette(black, o).empty());
  o.kernel_size = 4;
  EXPECT_THROW(ExtractSilhouette(black, o), Error);
  EXPECT_THROW(ExtractSilhouette(cv::Mat(), SilhouetteOptions{}), Error);
}

TEST(Silhouette, AnalyzeMaskKeepsAGivenMaskAsIs) {
  cv::Mat mask(80, 80, CV_8UC1, cv::Scalar(0));
  cv::rectangle(mask, cv::Rect(0, 10, 20, 20), cv::Scalar(1), cv::FILLED);  // any non-zero is object
  cv::rectangle(mask, cv::Rect(50, 50, 3, 3), cv::Scalar(7), cv::FILLED);
  const Silhouette all = AnalyzeMask(mask, SilhouetteOptions::NoCleaning());
  EXPECT_EQ(all.area_px, 409);
  EXPECT_TRUE(all.touches_border);
  const Silhouette cleaned = AnalyzeMask(mask);  // default: the largest blob
  EXPECT_EQ(cleaned.area_px, 400);
}

TEST(Silhouette, MiddleburyDinoRecipeAndOtsuAgree) {
  FVG_REQUIRE_SHARED("images/middlebury_dinoSparseRing/dinoSR0001.png");
  const cv::Mat image =
      ReadImage(testing::SharedDatasets() / "images/middlebury_dinoSparseRing/dinoSR0001.png");
  SilhouetteOptions recipe;  // the dataset README's recipe: grey > 0.19 * 255, dilate 10, erode 7
  recipe.threshold_mode = ThresholdMode::kFixed;
  recipe.threshold = 0.19 * 255;
  recipe.dilate_iterations = 10;
  recipe.erode_iterations = 7;
  SilhouetteOptions otsu = recipe;
  otsu.threshold_mode = ThresholdMode::kOtsu;
  const Silhouette a = ExtractSilhouette(image, recipe);
  const Silhouette b = ExtractSilhouette(image, otsu);
  // The white dinosaur covers a large part of the 640x480 photo, one blob.
  EXPECT_GT(a.area_px, 0.2 * 640 * 480);
  EXPECT_LT(a.area_px, 0.7 * 640 * 480);
  int outer = 0;
  for (const auto& c : a.contours) outer += !c.is_hole;
  EXPECT_EQ(outer, 1);
  cv::Mat inter, uni;
  cv::bitwise_and(a.mask, b.mask, inter);
  cv::bitwise_or(a.mask, b.mask, uni);
  EXPECT_GT(cv::countNonZero(inter) / static_cast<double>(cv::countNonZero(uni)), 0.95);
}

}  // namespace
}  // namespace fvg
