#pragma once
// Silhouettes by classical blob analysis (stage 2): threshold (automatic, fixed, Otsu or
// colour key), iterative dilation/erosion or a closing sized by the object, connected
// components, the object's blobs, small-hole filling, a safety margin, centroid by image
// moments, outer and inner contour polygons.
//
// The default (ThresholdMode::kAuto and the relative cleaning) needs no flags on photos of an
// object on a uniform background (docs/reconstruction.md, "Silhouettes"):
//  1. background colour = the most common colour of the image border (2-pixel frame, colours
//     binned 16 levels per channel; the mean of the border pixels in the modal bin and its
//     neighbours), so a dark, bright or coloured background all work and an object that leaves
//     the frame on some sides does not matter as long as most of the border is background;
//  2. difference image = RMS over the colour channels of |pixel - background|, smoothed by a
//     Gaussian of `smoothing_px`;
//  3. hysteresis: Otsu's threshold of the difference image is the high level; pixels above
//     `low_fraction` x high that are connected to a pixel above high are object (the shaded
//     parts of a lit object stay attached to it, dark background texture does not);
//  4. blobs of at least `min_blob_area` and `blob_fraction` x the largest are kept (parts that
//     dark details separate from the rest stay in);
//  5. closing by a disc of `closing_fraction` x the object's scale (its equivalent radius
//     sqrt(area / pi), or `object_scale_px`), holes smaller than `small_hole_fraction` of the
//     object's area filled, and a final dilation by `margin_fraction` x the scale: a
//     silhouette that misses object pixels carves real object away, one a pixel too large only
//     adds a thin shell.
// Large holes are kept here; which of them are real (a mug handle) is decided across views
// (fvg/recon/silhouette_consistency.h).
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace fvg {

enum class ThresholdMode {
  kAuto,       // difference to the border's background colour, Otsu + hysteresis (see above)
  kFixed,      // grey > threshold is object
  kOtsu,       // Otsu's threshold on the grey image
  kColourKey,  // pixels within `key_tolerance` (Euclidean, BGR 0..255) of `key_colour` are background
};

// "auto" | "fixed" | "otsu" | "colour-key" (also "color-key"); throws fvg::Error otherwise.
ThresholdMode ParseThresholdMode(const std::string& text);
std::string ToString(ThresholdMode mode);

struct SilhouetteOptions {
  ThresholdMode threshold_mode = ThresholdMode::kAuto;
  double threshold = 0.19 * 255.0;                 // kFixed: grey level (0..255)
  cv::Scalar key_colour = cv::Scalar(0, 255, 0);  // kColourKey: BGR
  double key_tolerance = 60.0;                    // kColourKey: max BGR distance of background
  double smoothing_px = 1.0;   // kAuto: Gaussian sigma of the difference image (0 = none)
  double low_fraction = 0.6;   // kAuto: hysteresis low level / high level, in (0, 1]
  double min_contrast = 8.0;   // kAuto: Otsu level below this (grey levels) = no object in view
  bool invert = false;         // object darker than background (after thresholding: swap)
  // Iterative filter (the classic recipe form): dilate first, then erode (elliptic kernel).
  int dilate_iterations = 0;
  int erode_iterations = 0;
  int kernel_size = 3;         // odd, >= 3
  double min_blob_area = 50.0;  // px; smaller components are noise
  // Blobs of at least this fraction of the largest one are kept (1: the largest only; 0: every
  // blob of at least min_blob_area).
  double blob_fraction = 0.05;
  // Relative cleaning, sized by the object's scale (equivalent radius of its blobs, pixels):
  double object_scale_px = 0.0;       // > 0: use this scale (e.g. the median over a dataset's views)
  double closing_fraction = 0.05;     // closing disc radius / scale (0 = no closing)
  double small_hole_fraction = 0.02;  // holes below this fraction of the object's area are filled
  double margin_fraction = 0.01;      // final dilation radius / scale (0 = none)
  bool fill_holes = false;            // fill every hole (real holes such as a mug handle stay by default)

  bool Check(std::string* why = nullptr) const;
  // No morphology, no blob filtering, no hole filling, no margin.
  static SilhouetteOptions NoCleaning() {
    SilhouetteOptions o;
    o.min_blob_area = 0.0;
    o.blob_fraction = 0.0;
    o.closing_fraction = 0.0;
    o.small_hole_fraction = 0.0;
    o.margin_fraction = 0.0;
    return o;
  }
  // The classic form: a threshold and the iterative filter alone (the Middlebury recipe:
  // kFixed 0.19 * 255, dilate 10, erode 7), the largest blob, no relative cleaning.
  static SilhouetteOptions Classic(ThresholdMode mode, double threshold, int dilate, int erode) {
    SilhouetteOptions o;
    o.threshold_mode = mode;
    o.threshold = threshold;
    o.dilate_iterations = dilate;
    o.erode_iterations = erode;
    o.blob_fraction = 1.0;
    o.closing_fraction = 0.0;
    o.small_hole_fraction = 0.0;
    o.margin_fraction = 0.0;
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

  // How it was obtained (for summaries).
  double threshold_high = 0.0;       // kAuto: Otsu level of the difference image; kFixed/kOtsu: the threshold
  double threshold_low = 0.0;        // kAuto: hysteresis low level
  Eigen::Vector3d background_bgr = Eigen::Vector3d::Zero();  // kAuto: the border's background colour
  double object_scale_px = 0.0;      // equivalent radius of the kept blobs before closing (measured)
  int closing_radius_px = 0;         // relative closing actually applied
  int margin_px = 0;                 // relative margin actually applied
  int blobs_kept = 0;
  int holes_filled = 0;              // small holes filled (all holes with fill_holes)

  bool empty() const { return area_px <= 0.0; }
};

// Thresholds `image` (8-bit grey, BGR or BGRA; alpha is ignored) and cleans it as `options` say.
// An image with no object gives an empty Silhouette (area 0); callers decide whether that is an
// error. Throws fvg::Error on invalid options or an empty/unsupported image.
Silhouette ExtractSilhouette(const cv::Mat& image, const SilhouetteOptions& options);

// Analyses an existing mask (any non-zero pixel is object), applying the morphological, blob,
// hole and margin steps of `cleaning` (its threshold fields are ignored). Pass
// SilhouetteOptions::NoCleaning() to keep the mask exactly as given (only binarised to 0/255 and
// analysed).
Silhouette AnalyzeMask(const cv::Mat& mask, const SilhouetteOptions& cleaning = {});

// Holes of a 0/255 mask: connected background regions (4-connected) that do not touch the
// image border. Returns their label image (CV_32S, 0 = not a hole, k = hole k) and areas
// (areas[k - 1]); a background region that reaches the image border is open (the frame cuts
// it), not a hole.
int LabelHoles(const cv::Mat& mask, cv::Mat* labels, std::vector<int>* areas);
// The same on the object's bounding box grown by one pixel (`box`, clipped to the image; empty
// without object pixels): `labels` covers `box` only (the work follows the object, not the
// image).
int LabelHolesInBox(const cv::Mat& mask, cv::Rect* box, cv::Mat* labels, std::vector<int>* areas);

}  // namespace fvg
