#pragma once
// Silhouette polygons for the exact visual hull (SPEC stage 6): a mask's contours (outer and
// inner) become polygons in the ideal pinhole image of the view.
//
// Boundary. The mask (0/1) is upsampled 4x with bilinear interpolation and thresholded at 0.5:
// cv::findContours then follows the bilinear iso-0.5 outline (VisualHullTest's sub-pixel
// boundary, half-way between object and background pixel centres, corners cut diagonally) to
// within 1/8 px. cv::approxPolyDP simplifies each contour with epsilon `simplify_px` (default
// 0.5 px, in original pixels), so every polygon lies within 0.125 + simplify_px pixels of that
// outline and within simplify_px of the unsimplified contour.
//
// Outside the image (OutsideImagePolicy, the same enum and meaning as the sphere methods):
// - kOutside: the region is the object's contours (even-odd), nothing outside the image counts.
// - kInside (default) and kIgnoreView: the region is the complement of the *background* contours
//   inside the image (the background mask padded with one background sub-pixel, so a background
//   area touching the border ends 0.125 px beyond it): points projecting outside the image are
//   inside that view's silhouette and are not carved by it. kIgnoreView is treated as kInside.
// Distortion: contour points are undistorted (CameraIntrinsics::NormalizedFromImage) and mapped
// back with the same K, so polygons live in the ideal pinhole image.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "fvg/core/camera.h"
#include "fvg/recon/visual_hull_test.h"

namespace fvg {

struct HullPolygon {
  std::vector<Eigen::Vector2d> points;  // ideal-pinhole pixel coordinates, no repeated last point
  bool is_hole = false;                 // boundary of a hole of the region it belongs to
};

// One view's silhouette region as polygons. Region = even-odd union of `polygons` (outer ones
// counter-clockwise in (x, y) with positive signed area, holes clockwise), complemented when
// `inverted` (then the polygons bound the background and everything else, including what lies
// outside the image, is inside). Points behind the camera are never inside.
struct ViewPolygons {
  Camera camera;  // intrinsics' distortion is ignored (the polygons are already undistorted)
  std::vector<HullPolygon> polygons;
  bool inverted = false;
  // An object pixel lies on the image border (the object may extend beyond the image). When it
  // does not, the object lies inside this view's frustum, and the hull may be cut by it.
  bool touches_border = true;

  std::size_t NumEdges() const;
  // Point-in-region test of a world point (double precision; for tests and diagnostics).
  bool Contains(const Eigen::Vector3d& point_world) const;
};

struct SilhouettePolygonOptions {
  double simplify_px = 0.5;  // approxPolyDP epsilon in original pixels, 0 = no simplification
  OutsideImagePolicy outside_image = OutsideImagePolicy::kInside;
  double min_area_px = 0.0;  // contours of smaller |area| (original px^2) are dropped
  bool Check(std::string* why = nullptr) const;
};

// Polygons of one view's mask (CV_8UC1, non-zero = object, of the camera's size).
// Throws fvg::Error when the mask is empty, of another size or not 8-bit single channel.
ViewPolygons PolygonsFromMask(const Camera& camera, const cv::Mat& mask,
                              const SilhouettePolygonOptions& options = {});

// Signed area (positive = counter-clockwise in x-right / y-up orientation formula).
double SignedArea(const std::vector<Eigen::Vector2d>& polygon);

}  // namespace fvg
