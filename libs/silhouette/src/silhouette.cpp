#include "fvg/silhouette/silhouette.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "fvg/core/error.h"

namespace fvg {

ThresholdMode ParseThresholdMode(const std::string& text) {
  if (text == "fixed") return ThresholdMode::kFixed;
  if (text == "otsu") return ThresholdMode::kOtsu;
  if (text == "colour-key" || text == "color-key") return ThresholdMode::kColourKey;
  throw Error("unknown threshold mode '" + text + "' (expected fixed, otsu or colour-key)");
}

std::string ToString(ThresholdMode mode) {
  switch (mode) {
    case ThresholdMode::kFixed: return "fixed";
    case ThresholdMode::kOtsu: return "otsu";
    case ThresholdMode::kColourKey: return "colour-key";
  }
  return "?";
}

bool SilhouetteOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(threshold >= 0.0 && threshold <= 255.0)) return fail("threshold must be in [0, 255]");
  if (!(key_tolerance >= 0.0)) return fail("key_tolerance must be >= 0");
  if (dilate_iterations < 0 || erode_iterations < 0) return fail("dilate/erode iterations must be >= 0");
  // (Bounded so that one option cannot allocate a giant element or run for hours.)
  if (dilate_iterations > 10000 || erode_iterations > 10000) return fail("dilate/erode iterations must be <= 10000");
  if (kernel_size < 3 || kernel_size % 2 == 0 || kernel_size > 1023)
    return fail("kernel_size must be odd and in [3, 1023]");
  if (!(min_blob_area >= 0.0)) return fail("min_blob_area must be >= 0");
  return true;
}

namespace {

cv::Mat ToGrey(const cv::Mat& image) {
  cv::Mat grey;
  if (image.channels() == 1) {
    grey = image;
  } else if (image.channels() == 3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else if (image.channels() == 4) {
    cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY);
  } else {
    throw Error("silhouette: unsupported image with " + std::to_string(image.channels()) + " channels");
  }
  return grey;
}

cv::Mat Threshold(const cv::Mat& image, const SilhouetteOptions& o) {
  cv::Mat mask;
  switch (o.threshold_mode) {
    case ThresholdMode::kFixed: {
      cv::threshold(ToGrey(image), mask, o.threshold, 255, cv::THRESH_BINARY);
      break;
    }
    case ThresholdMode::kOtsu: {
      cv::threshold(ToGrey(image), mask, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
      break;
    }
    case ThresholdMode::kColourKey: {
      cv::Mat bgr;
      if (image.channels() == 3) bgr = image;
      else if (image.channels() == 4) cv::cvtColor(image, bgr, cv::COLOR_BGRA2BGR);
      else if (image.channels() == 1) cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
      else throw Error("silhouette: colour key needs a colour image");
      cv::Mat diff;
      cv::Mat key(bgr.size(), CV_32FC3, cv::Scalar(o.key_colour[0], o.key_colour[1], o.key_colour[2]));
      cv::Mat bgr_f;
      bgr.convertTo(bgr_f, CV_32FC3);
      cv::subtract(bgr_f, key, diff);
      cv::Mat sq;
      cv::multiply(diff, diff, sq);
      std::vector<cv::Mat> ch;
      cv::split(sq, ch);
      cv::Mat dist2 = ch[0] + ch[1] + ch[2];
      // Background: within the key tolerance; object: the rest.
      mask = dist2 > o.key_tolerance * o.key_tolerance;
      break;
    }
  }
  if (o.invert) cv::bitwise_not(mask, mask);
  return mask;
}

// Morphology, blob filtering and hole filling on a 0/255 mask; then the analysis.
Silhouette Clean(cv::Mat mask, const SilhouetteOptions& o) {
  if (o.dilate_iterations > 0 || o.erode_iterations > 0) {
    const cv::Mat kernel =
        cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(o.kernel_size, o.kernel_size));
    // Border value 0 so erosion does not eat blobs touching the border and dilation adds nothing.
    if (o.dilate_iterations > 0)
      cv::dilate(mask, mask, kernel, cv::Point(-1, -1), o.dilate_iterations, cv::BORDER_CONSTANT, cv::Scalar(0));
    if (o.erode_iterations > 0)
      cv::erode(mask, mask, kernel, cv::Point(-1, -1), o.erode_iterations, cv::BORDER_REPLICATE);
  }
  if (o.keep_largest_blob || o.min_blob_area > 0.0) {
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
    std::vector<std::uint8_t> keep(n, 0);
    int largest = -1;
    int largest_area = 0;
    for (int l = 1; l < n; ++l) {
      const int area = stats.at<int>(l, cv::CC_STAT_AREA);
      if (area < o.min_blob_area) continue;
      keep[l] = 1;
      if (area > largest_area) {
        largest_area = area;
        largest = l;
      }
    }
    if (o.keep_largest_blob) {
      std::fill(keep.begin(), keep.end(), 0);
      if (largest > 0) keep[largest] = 1;
    }
    cv::Mat cleaned(mask.size(), CV_8UC1, cv::Scalar(0));
    for (int y = 0; y < mask.rows; ++y) {
      const int* lab = labels.ptr<int>(y);
      std::uint8_t* out = cleaned.ptr<std::uint8_t>(y);
      for (int x = 0; x < mask.cols; ++x) out[x] = keep[lab[x]] ? 255 : 0;
    }
    mask = cleaned;
  }
  if (o.fill_holes) {
    std::vector<std::vector<cv::Point>> outer;
    cv::findContours(mask.clone(), outer, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    cv::drawContours(mask, outer, -1, cv::Scalar(255), cv::FILLED);
  }

  Silhouette s;
  s.mask = mask;
  const cv::Moments m = cv::moments(mask, true);
  s.area_px = m.m00;
  if (m.m00 > 0) {
    s.centroid = Eigen::Vector2d(m.m10 / m.m00, m.m01 / m.m00);
    s.bbox = cv::boundingRect(mask);
    s.touches_border = s.bbox.x == 0 || s.bbox.y == 0 || s.bbox.x + s.bbox.width == mask.cols ||
                       s.bbox.y + s.bbox.height == mask.rows;
    std::vector<std::vector<cv::Point>> contours;
    std::vector<cv::Vec4i> hierarchy;
    cv::findContours(mask.clone(), contours, hierarchy, cv::RETR_CCOMP, cv::CHAIN_APPROX_NONE);
    for (std::size_t i = 0; i < contours.size(); ++i) {
      Contour c;
      c.is_hole = hierarchy[i][3] >= 0;  // RETR_CCOMP: holes have a parent
      c.points.reserve(contours[i].size());
      for (const cv::Point& p : contours[i]) c.points.emplace_back(p.x, p.y);
      s.contours.push_back(std::move(c));
    }
  }
  return s;
}

}  // namespace

Silhouette ExtractSilhouette(const cv::Mat& image, const SilhouetteOptions& options) {
  std::string why;
  Require(options.Check(&why), "silhouette options: ", why);
  Require(!image.empty(), "silhouette: empty image");
  Require(image.depth() == CV_8U, "silhouette: image must be 8-bit");
  return Clean(Threshold(image, options), options);
}

Silhouette AnalyzeMask(const cv::Mat& mask, const SilhouetteOptions& cleaning) {
  std::string why;
  Require(cleaning.Check(&why), "silhouette options: ", why);
  Require(!mask.empty(), "silhouette: empty mask");
  cv::Mat grey = mask.channels() == 1 ? mask : ToGrey(mask);
  if (grey.depth() != CV_8U) grey.convertTo(grey, CV_8U);
  cv::Mat binary = grey > 0;
  return Clean(binary, cleaning);
}

}  // namespace fvg
