#pragma once
// Silhouettes by classical blob analysis (SPEC stage 2): threshold (fixed, Otsu or colour key),
// iterative dilation/erosion, connected components, the object's blob (the largest one),
// optional hole filling, centroid by image moments, outer and inner contour polygons.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace fvg {

enum class ThresholdMode {
  kFixed,      // grey > threshold is object
  kOtsu,       // Otsu's threshold on the grey image
  kColourKey,  // pixels within `key_tolerance` (Euclidean, BGR 0..255) of `key_colour` are background
};

// "fixed" | "otsu" | "colour-key" (also "color-key"); throws fvg::Error on anything else.
ThresholdMode ParseThresholdMode(const std::string& text);
std::string ToString(ThresholdMode mode);

struct SilhouetteOptions {
  ThresholdMode threshold_mode = ThresholdMode::kOtsu;
  double threshold = 0.19 * 255.0;                 // kFixed: grey level (0..255)
  cv::Scalar key_colour = cv::Scalar(0, 255, 0);  // kColourKey: BGR
  double key_tolerance = 60.0;                    // kColourKey: max BGR distance of background
  bool invert = false;            // object darker than background (after thresholding: swap)
  int dilate_iterations = 0;      // morphological closing-like filter: dilate first ...
  int erode_iterations = 0;       // ... then erode (the Middlebury dino recipe: 10 then 7)
  int kernel_size = 3;            // odd, >= 3; elliptic structuring element
  double min_blob_area = 50.0;    // px; smaller components are noise
  bool keep_largest_blob = true;  // keep only the object's blob (largest); false keeps all >= min area
  bool fill_holes = false;        // fill inner holes (real holes such as a mug handle stay by default)

  bool Check(std::string* why = nullptr) const;
  // No morphology, no blob filtering, no hole filling.
  static SilhouetteOptions NoCleaning() {
    SilhouetteOptions o;
    o.min_blob_area = 0.0;
    o.keep_largest_blob = false;
    return o;
  }
};

struct Contour {
  std::vector<Eigen::Vector2d> points;  // pixel coordinates (centres of boundary pixels)
  bool is_hole = false;                 // inner contour (boundary of a hole in the blob)
};

struct Silhouette {
  cv::Mat mask;  // CV_8UC1, 0 background / 255 object
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();  // by image moments of `mask`, pixels
  double area_px = 0.0;                                // number of object pixels
  std::vector<Contour> contours;  // outer and inner, polygons as returned by cv::findContours
  cv::Rect bbox;                  // of the object pixels (empty when no object)
  bool touches_border = false;    // an object pixel lies on the image border

  bool empty() const { return area_px <= 0.0; }
};

// Thresholds `image` (8-bit grey, BGR or BGRA; for BGRA with kOtsu/kFixed the grey of BGR is
// used) and cleans it as `options` say. An image with no object gives an empty Silhouette
// (area 0); callers decide whether that is an error. Throws fvg::Error on invalid options or an
// empty/unsupported image.
Silhouette ExtractSilhouette(const cv::Mat& image, const SilhouetteOptions& options);

// Analyses an existing mask (any non-zero pixel is object), applying the morphological and blob
// filters of `cleaning` (its threshold fields are ignored). With default options it keeps the
// largest blob of at least min_blob_area; pass SilhouetteOptions::NoCleaning() to keep the mask
// exactly as given (only binarised to 0/255 and analysed).
Silhouette AnalyzeMask(const cv::Mat& mask, const SilhouetteOptions& cleaning = {});

}  // namespace fvg
