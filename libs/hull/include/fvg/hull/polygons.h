#pragma once
// Silhouette polygons for the exact visual hull (stage 6): a mask's contours (outer and
// inner) become polygons in the ideal pinhole image of the view.
//
// Boundary. The iso-0.5 line of the mask's bilinear interpolation (0/1 values at pixel centres)
// is traced by marching squares: vertices at the midpoints between an object and a background
// pixel centre, one straight segment per cell (corners cut diagonally). These chords are within
// 0.061 px of the bilinear level line; in a saddle cell (object pixels only diagonally adjacent,
// where the level set is a cross) the object is kept connected through the cell centre, the
// contour lying up to 0.354 px from the cross. Contours of one level set are simple and
// pairwise disjoint. They are simplified together, topology-preserving (CGAL
// Polyline_simplification_2 on one constrained triangulation per view): every removed vertex
// lies within `simplify_px` (default 0.5 px) of its replacing edge, so every polygon lies within
// simplify_px of its unsimplified contour (both ways), i.e. within simplify_px + 0.061 px of the
// bilinear iso-0.5 line (simplify_px + 0.354 px in saddle cells; plus sqrt(2) perturb_px), and
// no edge of a view crosses or touches another edge of that view (except consecutive edges at
// their shared vertex): the polygons of a view are simple and pairwise disjoint, without
// zero-width strips. The same mask always gives the same polygons.
//
// Outside the image (OutsideImagePolicy, the same enum and meaning as the sphere methods):
// - kOutside: the region is the object's contours (even-odd), nothing outside the image counts
//   (the mask is padded with background: an object touching the border ends at the image edge).
// - kInside (default) and kIgnoreView: the region is the complement of the *background* contours
//   inside the image (the background mask padded by replicating its border, then closed 1/8 px
//   beyond the image edge: a background area touching the border ends 0.125 px beyond it):
//   points projecting outside the image are inside that view's silhouette and are not carved by
//   it. kIgnoreView is treated as kInside.
// Distortion: contour points are undistorted (CameraIntrinsics::NormalizedFromImage) and mapped
// back with the same K before the simplification, so polygons live in the ideal pinhole image
// and the guarantees above hold there (simplify_px in ideal-image pixels).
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
  double simplify_px = 0.5;  // simplification tolerance (pixels), 0 = no simplification
  OutsideImagePolicy outside_image = OutsideImagePolicy::kInside;
  double min_area_px = 0.0;  // contours of smaller |area| (px^2, before simplification) are dropped
  // Deterministic offsets of every vertex by at most this (pixels, each coordinate), kept only
  // if the polygons stay simple and disjoint: puts lattice-exact polygons in general position
  // (the per-face exact hull leaves open edges on exactly collinear / concurrent configurations
  // of lattice polygons: YCB mug 30, banana 9; viewing edges need none). 0 = exact lattice.
  double perturb_px = 1e-5;
  bool Check(std::string* why = nullptr) const;
};

// Polygons of one view's mask (CV_8UC1, non-zero = object, of the camera's size).
// Throws fvg::Error when the mask is empty, of another size or not 8-bit single channel.
ViewPolygons PolygonsFromMask(const Camera& camera, const cv::Mat& mask,
                              const SilhouettePolygonOptions& options = {});

// Signed area (positive = counter-clockwise in x-right / y-up orientation formula).
double SignedArea(const std::vector<Eigen::Vector2d>& polygon);

}  // namespace fvg
