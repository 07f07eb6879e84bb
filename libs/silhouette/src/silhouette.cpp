#include "fvg/silhouette/silhouette.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "fvg/core/error.h"

namespace fvg {

ThresholdMode ParseThresholdMode(const std::string& text) {
  if (text == "auto") return ThresholdMode::kAuto;
  if (text == "fixed") return ThresholdMode::kFixed;
  if (text == "otsu") return ThresholdMode::kOtsu;
  if (text == "colour-key" || text == "color-key") return ThresholdMode::kColourKey;
  throw Error("unknown threshold mode '" + text + "' (expected auto, fixed, otsu or colour-key)");
}

std::string ToString(ThresholdMode mode) {
  switch (mode) {
    case ThresholdMode::kAuto: return "auto";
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
  if (!(smoothing_px >= 0.0 && smoothing_px <= 20.0)) return fail("smoothing_px must be in [0, 20]");
  if (!(low_fraction > 0.0 && low_fraction <= 1.0)) return fail("low_fraction must be in (0, 1]");
  if (!(min_contrast >= 0.0 && min_contrast < 255.0)) return fail("min_contrast must be in [0, 255)");
  if (dilate_iterations < 0 || erode_iterations < 0) return fail("dilate/erode iterations must be >= 0");
  // (Bounded so that one option cannot allocate a giant element or run for hours.)
  if (dilate_iterations > 10000 || erode_iterations > 10000) return fail("dilate/erode iterations must be <= 10000");
  if (kernel_size < 3 || kernel_size % 2 == 0 || kernel_size > 1023)
    return fail("kernel_size must be odd and in [3, 1023]");
  if (!(min_blob_area >= 0.0)) return fail("min_blob_area must be >= 0");
  if (!(blob_fraction >= 0.0 && blob_fraction <= 1.0)) return fail("blob_fraction must be in [0, 1]");
  if (!(object_scale_px >= 0.0) || !std::isfinite(object_scale_px)) return fail("object_scale_px must be >= 0");
  if (!(closing_fraction >= 0.0 && closing_fraction <= 1.0)) return fail("closing_fraction must be in [0, 1]");
  if (!(small_hole_fraction >= 0.0 && small_hole_fraction <= 1.0))
    return fail("small_hole_fraction must be in [0, 1]");
  if (!(margin_fraction >= 0.0 && margin_fraction <= 0.5)) return fail("margin_fraction must be in [0, 0.5]");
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

cv::Mat ToBgrOrGrey(const cv::Mat& image) {
  if (image.channels() == 1 || image.channels() == 3) return image;
  if (image.channels() == 4) {
    cv::Mat bgr;
    cv::cvtColor(image, bgr, cv::COLOR_BGRA2BGR);
    return bgr;
  }
  throw Error("silhouette: unsupported image with " + std::to_string(image.channels()) + " channels");
}

// The border's most common colour: colours of a 2-pixel frame binned by 16 levels per channel;
// the mean of the pixels in the modal bin and its neighbouring bins (a uniform background whose
// colour sits on a bin edge is not split).
Eigen::Vector3d BorderBackground(const cv::Mat& image) {
  const int channels = image.channels();
  const int w = image.cols, h = image.rows;
  const int frame = std::min({2, w, h});
  std::vector<std::array<int, 3>> colours;
  auto add = [&](int x, int y) {
    const std::uint8_t* p = image.ptr<std::uint8_t>(y) + static_cast<std::ptrdiff_t>(x) * channels;
    colours.push_back({p[0], channels > 1 ? p[1] : p[0], channels > 1 ? p[2] : p[0]});
  };
  for (int k = 0; k < frame; ++k) {
    for (int x = 0; x < w; ++x) {
      add(x, k);
      if (h - 1 - k != k) add(x, h - 1 - k);
    }
    for (int y = frame; y < h - frame; ++y) {
      add(k, y);
      if (w - 1 - k != k) add(w - 1 - k, y);
    }
  }
  std::vector<int> histogram(16 * 16 * 16, 0);
  auto bin = [](const std::array<int, 3>& c) { return (c[0] >> 4) * 256 + (c[1] >> 4) * 16 + (c[2] >> 4); };
  for (const auto& c : colours) ++histogram[bin(c)];
  const int mode = static_cast<int>(std::max_element(histogram.begin(), histogram.end()) - histogram.begin());
  const int mb = mode / 256, mg = (mode / 16) % 16, mr = mode % 16;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double n = 0;
  for (const auto& c : colours) {
    if (std::abs((c[0] >> 4) - mb) <= 1 && std::abs((c[1] >> 4) - mg) <= 1 && std::abs((c[2] >> 4) - mr) <= 1) {
      sum += Eigen::Vector3d(c[0], c[1], c[2]);
      n += 1;
    }
  }
  return n > 0 ? Eigen::Vector3d(sum / n) : Eigen::Vector3d::Zero();
}

// kAuto (see the header): difference to the background, Otsu's high level, hysteresis.
cv::Mat AutoThreshold(const cv::Mat& image, const SilhouetteOptions& o, Silhouette* info) {
  const cv::Mat colour = ToBgrOrGrey(image);
  const Eigen::Vector3d bg = BorderBackground(colour);
  info->background_bgr = bg;
  const int channels = colour.channels();
  cv::Mat difference(colour.size(), CV_32F);
  for (int y = 0; y < colour.rows; ++y) {
    const std::uint8_t* p = colour.ptr<std::uint8_t>(y);
    float* out = difference.ptr<float>(y);
    for (int x = 0; x < colour.cols; ++x) {
      double sum = 0;
      for (int c = 0; c < channels; ++c) {
        const double d = p[x * channels + c] - bg[c];
        sum += d * d;
      }
      out[x] = static_cast<float>(std::sqrt(sum / channels));
    }
  }
  if (o.smoothing_px > 0)
    cv::GaussianBlur(difference, difference, cv::Size(0, 0), o.smoothing_px, o.smoothing_px, cv::BORDER_REPLICATE);
  cv::Mat difference8, unused;
  difference.convertTo(difference8, CV_8U);  // rounds and saturates
  const double high = cv::threshold(difference8, unused, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  const double low = o.low_fraction * high;
  info->threshold_high = high;
  info->threshold_low = low;
  cv::Mat mask(colour.size(), CV_8UC1, cv::Scalar(0));
  if (high < o.min_contrast) return mask;  // nothing stands out from the background
  const cv::Mat low_set = difference8 > low;
  cv::Mat labels;
  const int n = cv::connectedComponents(low_set, labels, 8, CV_32S);
  std::vector<std::uint8_t> keep(n, 0);
  for (int y = 0; y < labels.rows; ++y) {
    const std::uint8_t* d = difference8.ptr<std::uint8_t>(y);
    const int* l = labels.ptr<int>(y);
    for (int x = 0; x < labels.cols; ++x)
      if (d[x] > high) keep[l[x]] = 1;
  }
  keep[0] = 0;
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    std::uint8_t* out = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < labels.cols; ++x) out[x] = keep[l[x]] ? 255 : 0;
  }
  return mask;
}

cv::Mat Threshold(const cv::Mat& image, const SilhouetteOptions& o, Silhouette* info) {
  cv::Mat mask;
  switch (o.threshold_mode) {
    case ThresholdMode::kAuto: {
      mask = AutoThreshold(image, o, info);
      break;
    }
    case ThresholdMode::kFixed: {
      cv::threshold(ToGrey(image), mask, o.threshold, 255, cv::THRESH_BINARY);
      info->threshold_high = info->threshold_low = o.threshold;
      break;
    }
    case ThresholdMode::kOtsu: {
      info->threshold_high = info->threshold_low =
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

cv::Mat Disc(int radius) { return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1)); }

// Keeps the components of at least min_blob_area and blob_fraction x the largest.
cv::Mat SelectBlobs(const cv::Mat& mask, const SilhouetteOptions& o, int* kept) {
  // Labelled within the box of the foreground (a fraction of the image): outside it there is
  // nothing to label, and inside it the raster order, so the labels, are those of the image.
  const cv::Rect box = cv::boundingRect(mask);
  *kept = 0;
  if (box.area() == 0) return cv::Mat(mask.size(), CV_8UC1, cv::Scalar(0));
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask(box), labels, stats, centroids, 8, CV_32S);
  int largest = -1, largest_area = 0;
  for (int l = 1; l < n; ++l) {
    const int area = stats.at<int>(l, cv::CC_STAT_AREA);
    if (area >= o.min_blob_area && area > largest_area) {
      largest_area = area;
      largest = l;
    }
  }
  std::vector<std::uint8_t> keep(n, 0);
  for (int l = 1; l < n; ++l) {
    const int area = stats.at<int>(l, cv::CC_STAT_AREA);
    const bool ok = o.blob_fraction >= 1.0 ? l == largest
                                           : area >= o.min_blob_area && area >= o.blob_fraction * largest_area;
    if (largest > 0 && ok) {
      keep[l] = 1;
      ++*kept;
    }
  }
  cv::Mat out(mask.size(), CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < box.height; ++y) {
    const int* lab = labels.ptr<int>(y);
    std::uint8_t* row = out.ptr<std::uint8_t>(box.y + y) + box.x;
    for (int x = 0; x < box.width; ++x) row[x] = keep[lab[x]] ? 255 : 0;
  }
  return out;
}

// Morphology, blobs, holes and margin on a 0/255 mask; then the analysis.
Silhouette Clean(cv::Mat mask, const SilhouetteOptions& o, Silhouette s) {
  if (o.dilate_iterations > 0 || o.erode_iterations > 0) {
    const cv::Mat kernel =
        cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(o.kernel_size, o.kernel_size));
    // Border value 0 so erosion does not eat blobs touching the border and dilation adds nothing.
    if (o.dilate_iterations > 0)
      cv::dilate(mask, mask, kernel, cv::Point(-1, -1), o.dilate_iterations, cv::BORDER_CONSTANT, cv::Scalar(0));
    if (o.erode_iterations > 0)
      cv::erode(mask, mask, kernel, cv::Point(-1, -1), o.erode_iterations, cv::BORDER_REPLICATE);
  }
  if (o.min_blob_area > 0.0 || o.blob_fraction > 0.0) mask = SelectBlobs(mask, o, &s.blobs_kept);
  const double area = cv::countNonZero(mask);
  s.object_scale_px = std::sqrt(area / M_PI);
  const double scale = o.object_scale_px > 0 ? o.object_scale_px : s.object_scale_px;
  if (area > 0 && o.closing_fraction > 0) {
    const int r = static_cast<int>(std::lround(o.closing_fraction * scale));
    if (r >= 1) {
      // Replicated border: an object cut by the frame continues beyond it rather than ending there.
      cv::Mat padded;
      cv::copyMakeBorder(mask, padded, r, r, r, r, cv::BORDER_REPLICATE);
      cv::morphologyEx(padded, padded, cv::MORPH_CLOSE, Disc(r));
      mask = padded(cv::Rect(r, r, mask.cols, mask.rows)).clone();
      s.closing_radius_px = r;
    }
  }
  if (area > 0 && o.small_hole_fraction > 0) {
    cv::Mat holes;  // on `box`
    cv::Rect box;
    std::vector<int> hole_areas;
    const int n = LabelHolesInBox(mask, &box, &holes, &hole_areas);
    const double object_area = cv::countNonZero(mask);
    std::vector<std::uint8_t> fill(n + 1, 0);
    for (int k = 1; k <= n; ++k)
      if (hole_areas[k - 1] < o.small_hole_fraction * object_area) {
        fill[k] = 1;
        ++s.holes_filled;
      }
    if (s.holes_filled > 0)
      for (int y = 0; y < box.height; ++y) {
        const int* l = holes.ptr<int>(y);
        std::uint8_t* row = mask.ptr<std::uint8_t>(box.y + y) + box.x;
        for (int x = 0; x < box.width; ++x)
          if (fill[l[x]]) row[x] = 255;
      }
  }
  if (area > 0 && o.margin_fraction > 0) {
    const int m = static_cast<int>(std::lround(o.margin_fraction * scale));
    if (m >= 1) {
      cv::dilate(mask, mask, Disc(m), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
      s.margin_px = m;
    }
  }
  if (o.fill_holes) {
    cv::Mat holes;  // on `box`
    cv::Rect box;
    std::vector<int> hole_areas;
    s.holes_filled += LabelHolesInBox(mask, &box, &holes, &hole_areas);
    if (box.area() > 0) mask(box).setTo(255, holes > 0);
  }

  s.mask = mask;
  // Moments and contours on the object's bounding box only (the rest is background).
  const cv::Rect box = cv::boundingRect(mask);
  s.area_px = 0.0;
  if (box.area() > 0) {
    const cv::Moments m = cv::moments(mask(box), true);
    s.area_px = m.m00;
    // The box's moments moved to the image origin: sums of integers, exact in double, so the
    // centroid is the one of the whole image's moments to the last bit.
    s.centroid = Eigen::Vector2d((m.m10 + box.x * m.m00) / m.m00, (m.m01 + box.y * m.m00) / m.m00);
    s.bbox = box;
    s.touches_border = s.bbox.x == 0 || s.bbox.y == 0 || s.bbox.x + s.bbox.width == mask.cols ||
                       s.bbox.y + s.bbox.height == mask.rows;
    std::vector<std::vector<cv::Point>> contours;
    std::vector<cv::Vec4i> hierarchy;
    // findContours leaves its input unchanged (OpenCV >= 3.2) and pads the box with background.
    cv::findContours(mask(box), contours, hierarchy, cv::RETR_CCOMP, cv::CHAIN_APPROX_NONE, box.tl());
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

int LabelHolesInBox(const cv::Mat& mask, cv::Rect* box, cv::Mat* labels, std::vector<int>* areas) {
  areas->clear();
  // Every hole lies within the object's bounding box, and the background beyond the box is one
  // region open to the frame. Labelled on the box grown by a pixel (clipped to the image): a
  // region there touches the rectangle's edge exactly when it reaches the image border (the
  // grown pixels are background connected to the rest beyond the box, or the image border).
  const cv::Rect object = cv::boundingRect(mask);
  *box = object.area() > 0
             ? cv::Rect(object.x - 1, object.y - 1, object.width + 2, object.height + 2) & cv::Rect(0, 0, mask.cols, mask.rows)
             : cv::Rect();
  if (box->area() == 0) {
    labels->release();
    return 0;
  }
  const cv::Mat background = mask(*box) == 0;
  cv::Mat all, stats, centroids;
  const int n = cv::connectedComponentsWithStats(background, all, stats, centroids, 4, CV_32S);
  std::vector<int> renumber(n, 0);
  for (int l = 1; l < n; ++l) {
    const int x = stats.at<int>(l, cv::CC_STAT_LEFT), y = stats.at<int>(l, cv::CC_STAT_TOP);
    const int w = stats.at<int>(l, cv::CC_STAT_WIDTH), h = stats.at<int>(l, cv::CC_STAT_HEIGHT);
    if (x == 0 || y == 0 || x + w == box->width || y + h == box->height) continue;  // open to the frame
    areas->push_back(stats.at<int>(l, cv::CC_STAT_AREA));
    renumber[l] = static_cast<int>(areas->size());
  }
  labels->create(box->size(), CV_32S);
  for (int y = 0; y < box->height; ++y) {
    const int* in = all.ptr<int>(y);
    int* out = labels->ptr<int>(y);
    for (int x = 0; x < box->width; ++x) out[x] = renumber[in[x]];
  }
  return static_cast<int>(areas->size());
}

int LabelHoles(const cv::Mat& mask, cv::Mat* labels, std::vector<int>* areas) {
  cv::Rect box;
  cv::Mat in_box;
  const int n = LabelHolesInBox(mask, &box, &in_box, areas);
  labels->create(mask.size(), CV_32S);
  labels->setTo(0);
  if (box.area() > 0) in_box.copyTo((*labels)(box));
  return n;
}

Silhouette ExtractSilhouette(const cv::Mat& image, const SilhouetteOptions& options) {
  std::string why;
  Require(options.Check(&why), "silhouette options: ", why);
  Require(!image.empty(), "silhouette: empty image");
  Require(image.depth() == CV_8U, "silhouette: image must be 8-bit");
  Silhouette info;
  const cv::Mat mask = Threshold(image, options, &info);
  return Clean(mask, options, std::move(info));
}

Silhouette AnalyzeMask(const cv::Mat& mask, const SilhouetteOptions& cleaning) {
  std::string why;
  Require(cleaning.Check(&why), "silhouette options: ", why);
  Require(!mask.empty(), "silhouette: empty mask");
  cv::Mat grey = mask.channels() == 1 ? mask : ToGrey(mask);
  if (grey.depth() != CV_8U) grey.convertTo(grey, CV_8U);
  cv::Mat binary = grey > 0;
  return Clean(binary, cleaning, Silhouette{});
}

}  // namespace fvg
