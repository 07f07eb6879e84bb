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

double IoU(const cv::Mat& a, const cv::Mat& b) {
  return static_cast<double>(cv::countNonZero(a & b)) / cv::countNonZero(a | b);
}

// An annulus (disk with a real hole) of radii r_out, r_in around c, rasterised at pixel centres.
cv::Mat AnnulusMask(cv::Size size, cv::Point2d c, double r_out, double r_in) {
  cv::Mat mask(size, CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x) {
      const double r = std::hypot(x - c.x, y - c.y);
      if (r <= r_out && r >= r_in) mask.at<std::uint8_t>(y, x) = 255;
    }
  return mask;
}

// Background `bg`, the annulus in `fg`, and salt noise specks away from it.
cv::Mat AnnulusImage(cv::Point2d c, double r_out, double r_in, cv::Scalar bg = cv::Scalar(20, 20, 20),
                     cv::Scalar fg = cv::Scalar(200, 210, 220), int noise_specks = 30) {
  cv::Mat img(240, 320, CV_8UC3, bg);
  img.setTo(fg, AnnulusMask(img.size(), c, r_out, r_in));
  std::mt19937 rng(5);
  for (int k = 0; k < noise_specks; ++k) {
    const int x = rng() % img.cols, y = rng() % img.rows;
    if (std::hypot(x - c.x, y - c.y) > r_out + 5) img.at<cv::Vec3b>(y, x) = cv::Vec3b(255, 255, 255);
  }
  return img;
}

// Fraction of the pixels of `part` that `whole` holds.
double Held(const cv::Mat& part, const cv::Mat& whole) {
  return static_cast<double>(cv::countNonZero(part & whole)) / cv::countNonZero(part);
}

TEST(Silhouette, AutoFindsTheBlobItsCentroidAndRealHoleWithItsMargin) {
  const cv::Point2d c(150.3, 110.7);
  const Silhouette s = ExtractSilhouette(AnnulusImage(c, 60, 25), SilhouetteOptions{});
  ASSERT_FALSE(s.empty());
  // The relative sizes follow the object's equivalent radius: closing 5 %, margin 1 %.
  const double scale = std::sqrt(60.0 * 60.0 - 25.0 * 25.0);
  EXPECT_NEAR(s.object_scale_px, scale, 0.03 * scale);
  EXPECT_EQ(s.closing_radius_px, static_cast<int>(std::lround(0.05 * s.object_scale_px)));
  EXPECT_EQ(s.margin_px, static_cast<int>(std::lround(0.01 * s.object_scale_px)));
  EXPECT_EQ(s.margin_px, 1);
  // Nothing of the object is missed, and the outline lies within the margin + 1.5 px outside it
  // (the hysteresis counts partly covered pixels of the smoothed edge as object).
  const int m = s.margin_px;
  EXPECT_GT(Held(AnnulusMask(s.mask.size(), c, 60, 25), s.mask), 0.999);
  EXPECT_GT(Held(s.mask, AnnulusMask(s.mask.size(), c, 60 + m + 1.5, 25 - m - 1.5)), 0.999);
  EXPECT_NEAR(s.centroid.x(), c.x, 0.3);
  EXPECT_NEAR(s.centroid.y(), c.y, 0.3);
  int outer = 0, holes = 0;
  for (const auto& ct : s.contours) (ct.is_hole ? holes : outer)++;
  EXPECT_EQ(outer, 1);  // the specks are gone (smaller than min_blob_area)
  EXPECT_EQ(holes, 1);  // the hole (21 % of the area) is large: kept
  EXPECT_NEAR(s.background_bgr.x(), 20, 1.0);
  EXPECT_GT(s.threshold_high, 20);
  EXPECT_LT(s.threshold_high, 200);
}

TEST(Silhouette, AutoWorksOnBrightDarkAndColouredBackgroundsWithoutFlags) {
  const cv::Point2d c(160, 120);
  const cv::Mat truth = AnnulusMask(cv::Size(320, 240), c, 70, 0);
  const cv::Mat bound = AnnulusMask(cv::Size(320, 240), c, 71.5, 0);
  // A dark object on white, a bright one on black, a red one on a green screen.
  for (const auto& [bg, fg] : std::vector<std::pair<cv::Scalar, cv::Scalar>>{
           {cv::Scalar(245, 245, 245), cv::Scalar(40, 30, 20)},
           {cv::Scalar(5, 5, 5), cv::Scalar(180, 180, 180)},
           {cv::Scalar(0, 255, 0), cv::Scalar(40, 40, 200)}}) {
    SilhouetteOptions o;
    o.margin_fraction = 0;  // compare with the exact disc
    const Silhouette s = ExtractSilhouette(AnnulusImage(c, 70, 0, bg, fg, 0), o);
    EXPECT_GT(Held(truth, s.mask), 0.999) << "background " << bg;
    EXPECT_GT(Held(s.mask, bound), 0.999) << "background " << bg;
  }
}

TEST(Silhouette, AutoKeepsShadedPartsAttachedAndDarkBackgroundTextureOut) {
  // A lit disc (grey 180) with a shaded band across it (grey 90) on black, and dark cloth
  // (grey 25) touching it: Otsu alone splits the disc at the band.
  cv::Mat img(240, 320, CV_8UC1, cv::Scalar(3));
  cv::rectangle(img, cv::Rect(0, 150, 120, 90), cv::Scalar(25), cv::FILLED);  // the cloth
  const cv::Mat disc = AnnulusMask(img.size(), cv::Point2d(170, 120), 80, 0);
  img.setTo(cv::Scalar(180), disc);
  cv::Mat band(img.size(), CV_8UC1, cv::Scalar(0));
  cv::rectangle(band, cv::Rect(0, 110, 320, 25), cv::Scalar(255), cv::FILLED);
  img.setTo(cv::Scalar(90), band & disc);
  SilhouetteOptions o;
  o.margin_fraction = 0;
  const Silhouette s = ExtractSilhouette(img, o);
  EXPECT_GT(Held(disc, s.mask), 0.999);
  EXPECT_GT(Held(s.mask, AnnulusMask(img.size(), cv::Point2d(170, 120), 81.5, 0)), 0.999);  // no cloth
  EXPECT_EQ(s.blobs_kept, 1);
  const SilhouetteOptions otsu = SilhouetteOptions::Classic(ThresholdMode::kOtsu, 0, 0, 0);
  EXPECT_LT(Held(disc, ExtractSilhouette(img, otsu).mask), 0.8);  // the plain threshold loses half
}

TEST(Silhouette, SmallHolesFilledLargeKeptClosingSizedByTheObject) {
  for (double size : {1.0, 2.0}) {
    // A square object with a small dark dent pattern (holes of 0.2 % of its area) and a large
    // hole (8 %); the same scene at twice the size scales every relative step.
    const int side = static_cast<int>(120 * size);
    cv::Mat img(static_cast<int>(240 * size), static_cast<int>(320 * size), CV_8UC1, cv::Scalar(10));
    const cv::Rect object(static_cast<int>(100 * size), static_cast<int>(60 * size), side, side);
    img(object).setTo(cv::Scalar(200));
    const int small = static_cast<int>(5 * size), large = static_cast<int>(34 * size);
    cv::rectangle(img, cv::Rect(object.x + side / 5, object.y + side / 5, small, small), cv::Scalar(10), cv::FILLED);
    cv::rectangle(img, cv::Rect(object.x + side / 2, object.y + side / 2, large, large), cv::Scalar(10), cv::FILLED);
    SilhouetteOptions o;
    o.closing_fraction = 0;  // the holes are not closed away here
    o.margin_fraction = 0;
    const Silhouette s = ExtractSilhouette(img, o);
    EXPECT_EQ(s.holes_filled, 1) << size;
    int holes = 0;
    for (const auto& c : s.contours) holes += c.is_hole;
    EXPECT_EQ(holes, 1) << size;
    // The exact area up to the outlines' 1.5-pixel bound (outer square and large hole).
    const double exact = side * side - large * large;
    EXPECT_GE(s.area_px, exact) << size;
    EXPECT_LE(s.area_px, exact + 1.5 * 4 * (side + large)) << size;
    const Silhouette closed = ExtractSilhouette(img, SilhouetteOptions{});
    EXPECT_EQ(closed.closing_radius_px, static_cast<int>(std::lround(0.05 * closed.object_scale_px))) << size;
    EXPECT_NEAR(closed.object_scale_px, size * std::sqrt(exact / (size * size) / M_PI), 0.03 * closed.object_scale_px)
        << size;
    // A given scale (e.g. the median over a dataset's views) replaces the blob's own.
    SilhouetteOptions given;
    given.object_scale_px = 200;
    const Silhouette scaled = ExtractSilhouette(img, given);
    EXPECT_EQ(scaled.closing_radius_px, 10);
    EXPECT_EQ(scaled.margin_px, 2);
  }
}

TEST(Silhouette, FillHolesOnlyWhenAsked) {
  SilhouetteOptions o = SilhouetteOptions::Classic(ThresholdMode::kOtsu, 0, 0, 0);
  o.fill_holes = true;
  const Silhouette s = ExtractSilhouette(AnnulusImage({160, 120}, 60, 25), o);
  EXPECT_NEAR(s.area_px, M_PI * 60 * 60, 0.02 * M_PI * 60 * 60);
  for (const auto& ct : s.contours) EXPECT_FALSE(ct.is_hole);
  // The classic form keeps the annulus exactly (no margin, no closing).
  const Silhouette plain = ExtractSilhouette(AnnulusImage({160, 120}, 60, 25), SilhouetteOptions::Classic(ThresholdMode::kOtsu, 0, 0, 0));
  EXPECT_NEAR(plain.area_px, M_PI * (60 * 60 - 25 * 25), 0.02 * M_PI * (60 * 60 - 25 * 25));
}

TEST(Silhouette, FixedThresholdInvertAndColourKey) {
  // Dark object on a bright background: fixed threshold with invert.
  cv::Mat img(100, 100, CV_8UC1, cv::Scalar(230));
  cv::rectangle(img, cv::Rect(20, 30, 40, 20), cv::Scalar(10), cv::FILLED);
  SilhouetteOptions o = SilhouetteOptions::Classic(ThresholdMode::kFixed, 128, 0, 0);
  o.invert = true;
  Silhouette s = ExtractSilhouette(img, o);
  EXPECT_EQ(s.area_px, 800);
  EXPECT_NEAR(s.centroid.x(), 39.5, 1e-9);
  EXPECT_NEAR(s.centroid.y(), 39.5, 1e-9);
  // Green screen.
  cv::Mat green(100, 100, CV_8UC3, cv::Scalar(0, 255, 0));
  cv::circle(green, cv::Point(50, 50), 20, cv::Scalar(40, 40, 200), cv::FILLED);
  SilhouetteOptions k = SilhouetteOptions::Classic(ThresholdMode::kColourKey, 0, 0, 0);
  s = ExtractSilhouette(green, k);
  EXPECT_NEAR(s.area_px, M_PI * 400, 40);
  EXPECT_EQ(ParseThresholdMode("color-key"), ThresholdMode::kColourKey);
  EXPECT_EQ(ParseThresholdMode("auto"), ThresholdMode::kAuto);
  EXPECT_THROW(ParseThresholdMode("magic"), Error);
}

TEST(Silhouette, DilateThenErodeClosesGaps) {
  // Two bars separated by a 3-pixel gap become one blob after dilate 3 / erode 3.
  cv::Mat img(60, 100, CV_8UC1, cv::Scalar(0));
  cv::rectangle(img, cv::Rect(10, 10, 30, 40), cv::Scalar(255), cv::FILLED);
  cv::rectangle(img, cv::Rect(43, 10, 30, 40), cv::Scalar(255), cv::FILLED);
  SilhouetteOptions o = SilhouetteOptions::Classic(ThresholdMode::kFixed, 128, 0, 0);
  EXPECT_EQ(ExtractSilhouette(img, o).area_px, 1200);  // only one bar (the largest/first)
  o.blob_fraction = 0.05;
  EXPECT_EQ(ExtractSilhouette(img, o).area_px, 2400);  // both bars: blobs of >= 5 % of the largest
  o.blob_fraction = 1.0;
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
  // A uniform image has no object for the automatic threshold either (no contrast).
  cv::Mat noisy(50, 50, CV_8UC1);
  cv::randu(noisy, 100, 104);
  EXPECT_TRUE(ExtractSilhouette(noisy, SilhouetteOptions{}).empty());
  o.kernel_size = 4;
  EXPECT_THROW(ExtractSilhouette(black, o), Error);
  SilhouetteOptions bad;
  bad.low_fraction = 0;
  EXPECT_THROW(ExtractSilhouette(black, bad), Error);
  bad = SilhouetteOptions{};
  bad.blob_fraction = 1.5;
  EXPECT_THROW(ExtractSilhouette(black, bad), Error);
  EXPECT_THROW(ExtractSilhouette(cv::Mat(), SilhouetteOptions{}), Error);
}

TEST(Silhouette, AnalyzeMaskKeepsAGivenMaskAsIs) {
  cv::Mat mask(80, 80, CV_8UC1, cv::Scalar(0));
  cv::rectangle(mask, cv::Rect(0, 10, 20, 20), cv::Scalar(1), cv::FILLED);  // any non-zero is object
  cv::rectangle(mask, cv::Rect(50, 50, 3, 3), cv::Scalar(7), cv::FILLED);
  const Silhouette all = AnalyzeMask(mask, SilhouetteOptions::NoCleaning());
  EXPECT_EQ(all.area_px, 409);
  EXPECT_TRUE(all.touches_border);
  const Silhouette cleaned = AnalyzeMask(mask, SilhouetteOptions::Classic(ThresholdMode::kAuto, 0, 0, 0));
  EXPECT_EQ(cleaned.area_px, 400);  // the largest blob
}

TEST(Silhouette, HolesOpenToTheFrameAreNotHoles) {
  cv::Mat mask(60, 60, CV_8UC1, cv::Scalar(255));
  cv::rectangle(mask, cv::Rect(20, 20, 10, 10), cv::Scalar(0), cv::FILLED);  // enclosed
  cv::rectangle(mask, cv::Rect(0, 40, 10, 10), cv::Scalar(0), cv::FILLED);   // cut by the frame
  cv::Mat labels;
  std::vector<int> areas;
  EXPECT_EQ(LabelHoles(mask, &labels, &areas), 1);
  EXPECT_EQ(areas, std::vector<int>{100});
  EXPECT_EQ(labels.at<int>(25, 25), 1);
  EXPECT_EQ(labels.at<int>(45, 5), 0);
}

// Holes against a flood fill of the background from the image border (4-connected): on random
// masks of discs and rings, some cut by the frame, the same hole pixels, and the labels in
// raster order of each hole's first pixel with its area; LabelHolesInBox is the same on its box.
TEST(Silhouette, HolesAreTheBackgroundAFloodFillFromTheBorderMisses) {
  std::mt19937 rng(3);
  int holes = 0, open = 0;
  for (int trial = 0; trial < 40; ++trial) {
    cv::Mat mask(120, 160, CV_8UC1, cv::Scalar(0));
    std::uniform_int_distribution<int> x(-20, 180), y(-20, 140), r(4, 30);
    for (int k = 0; k < 6; ++k) {
      const cv::Point c(x(rng), y(rng));
      const int outer = r(rng);
      cv::circle(mask, c, outer, cv::Scalar(255), cv::FILLED);
      if (k % 2) cv::circle(mask, c, outer / 2, cv::Scalar(0), cv::FILLED);  // a ring
    }
    // Truth: background pixels not reached from the border.
    cv::Mat padded;
    cv::copyMakeBorder(mask == 0, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(255));
    cv::floodFill(padded, cv::Point(0, 0), cv::Scalar(0), nullptr, cv::Scalar(), cv::Scalar(), 4);
    const cv::Mat truth = padded(cv::Rect(1, 1, mask.cols, mask.rows)) != 0;
    cv::Mat labels;
    std::vector<int> areas;
    const int n = LabelHoles(mask, &labels, &areas);
    holes += n;
    open += cv::countNonZero(mask == 0) > cv::countNonZero(truth);
    ASSERT_EQ(labels.size(), mask.size());
    EXPECT_EQ(cv::countNonZero((labels > 0) != truth), 0) << "trial " << trial;
    std::vector<int> first_label_seen, counted(n + 1, 0);
    for (int py = 0; py < mask.rows; ++py)
      for (int px = 0; px < mask.cols; ++px) {
        const int l = labels.at<int>(py, px);
        if (l > 0 && counted[l]++ == 0) first_label_seen.push_back(l);
      }
    for (int k = 0; k < static_cast<int>(first_label_seen.size()); ++k) EXPECT_EQ(first_label_seen[k], k + 1);
    ASSERT_EQ(static_cast<int>(areas.size()), n);
    for (int l = 1; l <= n; ++l) EXPECT_EQ(areas[l - 1], counted[l]);
    cv::Rect box;
    cv::Mat in_box;
    std::vector<int> box_areas;
    EXPECT_EQ(LabelHolesInBox(mask, &box, &in_box, &box_areas), n);
    EXPECT_EQ(box_areas, areas);
    if (n > 0) { EXPECT_EQ(cv::countNonZero(in_box != labels(box)), 0); }
    EXPECT_EQ(cv::countNonZero(labels) - (n > 0 ? cv::countNonZero(labels(box)) : 0), 0);
  }
  EXPECT_GE(holes, 40);  // rings enclose holes
  EXPECT_EQ(open, 40);   // and every mask has background open to the frame
}

// The Middlebury dino photo with no flags: the automatic threshold and relative cleaning give
// the documented recipe's silhouette (grey > 0.19 * 255, dilate 10, erode 7) without its holes
// (shading inside the object that the recipe's threshold takes for background).
TEST(Silhouette, MiddleburyDinoDefaultsMatchTheRecipe) {
  FVG_REQUIRE_SHARED("images/middlebury_dinoSparseRing/dinoSR0001.png");
  const cv::Mat image =
      ReadImage(testing::SharedDatasets() / "images/middlebury_dinoSparseRing/dinoSR0001.png");
  const Silhouette recipe = ExtractSilhouette(image, SilhouetteOptions::Classic(ThresholdMode::kFixed, 0.19 * 255, 10, 7));
  cv::Mat recipe_filled;
  {
    cv::Mat labels;
    std::vector<int> areas;
    LabelHoles(recipe.mask, &labels, &areas);
    recipe_filled = recipe.mask | (labels > 0);
  }
  SilhouetteOptions defaults;
  defaults.object_scale_px = 199;  // the median over the set's 16 views (fvg-silhouettes measures it)
  const Silhouette s = ExtractSilhouette(image, defaults);
  int outer = 0;
  for (const auto& c : s.contours) outer += !c.is_hole;
  EXPECT_EQ(outer, 1);
  EXPECT_GT(IoU(s.mask, recipe_filled), 0.98);
  EXPECT_GT(IoU(s.mask, recipe.mask), 0.97);
  // Without the relative cleaning, Otsu alone fragments the photo (the reason for the defaults).
  const Silhouette otsu = ExtractSilhouette(image, SilhouetteOptions::Classic(ThresholdMode::kOtsu, 0, 0, 0));
  EXPECT_LT(IoU(otsu.mask, recipe_filled), IoU(s.mask, recipe_filled));
}

}  // namespace
}  // namespace fvg
