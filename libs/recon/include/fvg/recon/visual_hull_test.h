#pragma once
// Point-in-visual-hull queries: "does this world point project inside every silhouette?",
// plus per-view signed distance fields that bound how far a point can move and stay outside a
// silhouette (safe steps for sphere compression, voxel carving, ray casting).
//
// Silhouette boundary. Each view keeps two fields on the pixel grid (interpolated bilinearly
// between pixel centres):
//  - phi, a signed distance from cv::distanceTransform (exact Euclidean): at a background pixel
//    (distance to the nearest object pixel) - 0.5, at an object pixel -((distance to the nearest
//    background pixel) - 0.5). It is sqrt(2)-Lipschitz after interpolation and gives safe steps
//    (the hot path keeps it in 1/16-pixel fixed point; SignedDistanceField() is the float one).
//  - with kSubpixel (default) the silhouette is {q : B(q) >= 0.5}, B the mask blurred by a
//    Gaussian of `boundary_sigma_px`: a sub-pixel estimate of a smooth outline from a binary
//    mask (a binary mask locates an outline that runs along pixel rows only to +-0.5 px: measured
//    worst error 0.38 px vs 0.61 px for nearest-pixel tests; with mask_is_coverage, anti-aliased
//    masks give 0.07 px; features one pixel wide survive with sigma <= 0.75). Per view, margins m_out/m_in (about 2 px) are measured so
//    that phi > m_out implies outside and phi < -m_in inside; SafeStep uses phi - m_out.
//  - with kPixel the silhouette is {q : mask(round(q)) != 0} (the nearest pixel decides).
// Distortion: when a camera has distortion, its mask is resampled once (nearest) into the ideal
// pinhole image with the same K, so that every query is a plain pinhole projection and
// projected 3D segments are straight 2D segments.
//
// Outside the image (see OutsideImagePolicy) and behind the camera: a point on or behind a
// camera's image plane is outside that view's viewing cone, hence outside the hull (it cannot be
// in the visual hull of that camera) -- except with kIgnoreView, which skips the view.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "fvg/core/camera.h"

namespace fvg {

// What a pixel outside the image means for that view.
enum class OutsideImagePolicy {
  kInside,      // the view cannot see there: counts as inside its silhouette (never carves); a
                // point no view sees is then inside the hull
  kOutside,     // counts as outside (carves everything the camera does not see)
  kIgnoreView,  // default: the view is skipped for that point (never carves), but a point that
                // no view sees inside its image is outside (no evidence of the object there)
};
// "inside" | "outside" | "ignore"; throws fvg::Error otherwise.
OutsideImagePolicy ParseOutsideImagePolicy(const std::string& text);
std::string ToString(OutsideImagePolicy policy);

enum class SilhouetteBoundary { kSubpixel, kPixel };
SilhouetteBoundary ParseSilhouetteBoundary(const std::string& text);  // "subpixel" | "pixel"; fvg::Error otherwise
std::string ToString(SilhouetteBoundary boundary);

struct VisualHullTestOptions {
  OutsideImagePolicy outside_image = OutsideImagePolicy::kIgnoreView;
  SilhouetteBoundary boundary = SilhouetteBoundary::kSubpixel;
  double boundary_sigma_px = 0.7;  // kSubpixel: Gaussian blur of the mask before the 0.5 level
  // false (the default): any non-zero mask pixel is object. true: grey levels are pixel coverage
  // (anti-aliased masks, alpha mattes): object where coverage >= 0.5, and the sub-pixel
  // boundary follows the coverage (binary masks know their outline only to about +-0.5 px
  // where it runs along pixel rows or columns; coverage masks to about 0.1 px).
  bool mask_is_coverage = false;
  // true: the reference construction, every per-view field over the whole image (OpenCV's
  // distance transforms; what the default is tested against). false (default): the work
  // follows the outline and the silhouette's box; every classification, margin and outline
  // sub-cell is the same, and the distance field the hot path reads is the same up to 32 px
  // outside the silhouette (beyond, a smaller lower bound: shorter safe steps there).
  bool dense_fields = false;
  // Points behind a camera: outside (default, exact cone definition) unless kIgnoreView.

  // A support plane the object rests on (a table), as (n, d) with |n| = 1: points with
  // n.x + d < 0 (below it) are outside the hull, whatever the views say. Cameras that all look
  // from above cannot carve under the object; without it the cones run on through the table.
  std::optional<Eigen::Vector4d> support_plane;

  // A ball known to hold the object: a verified bounding sphere (every point of its surface
  // carved by some view), or a region the dataset states. Points outside it are outside the
  // hull, whatever the views say. Views that all look from one side leave parts of the visual
  // hull that no view carves (under the object, or beyond what a view sees under `ignore`);
  // without the ball a sphere or voxel grid larger than the verified one keeps those parts.
  struct Ball {
    Eigen::Vector3d center = Eigen::Vector3d::Zero();
    double radius = 0.0;
  };
  std::optional<Ball> bounding_ball;

  bool Check(std::string* why = nullptr) const;
};

// Result of testing one view.
enum class ViewTest : std::uint8_t {
  kInside = 0,        // projects inside the silhouette
  kOutside = 1,       // projects outside the silhouette (inside the image)
  kOutsideImage = 2,  // projects outside the image (the policy decides what it means)
  kBehind = 3,        // on or behind the camera's image plane
};

class VisualHullTest {
 public:
  // `masks[i]`: CV_8UC1 (any non-zero = object) of cameras[i]'s size. Throws fvg::Error when
  // the counts or sizes differ, a camera is invalid or there are no views.
  VisualHullTest(std::vector<Camera> cameras, const std::vector<cv::Mat>& masks,
                 const VisualHullTestOptions& options = {});
  ~VisualHullTest();
  VisualHullTest(const VisualHullTest&) = delete;
  VisualHullTest& operator=(const VisualHullTest&) = delete;

  std::size_t NumViews() const;
  const Camera& camera(std::size_t view) const;
  const VisualHullTestOptions& options() const;

  // Inside the visual hull: inside (per the policy) every silhouette. Tests views in an order
  // that rejects early; adds the number of views projected to *projections when given.
  bool Contains(const Eigen::Vector3d& point_world, std::uint64_t* projections = nullptr) const;
  // Batch form (voxel carving etc.): inside[i] = Contains(points[i]). Single thread.
  void ContainsBatch(const std::vector<Eigen::Vector3d>& points, std::vector<std::uint8_t>* inside,
                     std::uint64_t* projections = nullptr) const;
  // Whether the point is on or above the support plane (true when there is none).
  bool AboveSupportPlane(const Eigen::Vector3d& point_world) const;
  // Whether the point is within the bounds the views do not provide: on or above the support
  // plane and inside the bounding ball (true when there are none).
  bool WithinBounds(const Eigen::Vector3d& point_world) const;
  // Sets (or, with nullopt, clears) options().bounding_ball after construction: the ball is
  // often known only once the views have been tested (a verified sphere). Not thread-safe:
  // call it before the test is shared.
  void SetBoundingBall(const std::optional<VisualHullTestOptions::Ball>& ball);
  // Number of views whose silhouette holds the point (views with kOutsideImage count per policy;
  // the support plane is not a view and is not counted).
  int CountViewsContaining(const Eigen::Vector3d& point_world) const;

  // One view: classification of a world point and, with `phi` given, the signed distance
  // (pixels, negative inside) at its projection (0 when kOutsideImage/kBehind).
  ViewTest TestView(std::size_t view, const Eigen::Vector3d& point_world, double* phi = nullptr) const;
  // Whether a ViewTest counts as inside for the hull (applies the policy).
  bool CountsAsInside(ViewTest result) const;

  // Signed distance phi (pixels) at an image point of the (undistorted) view, bilinear; for
  // pixels outside the image it follows the policy: kInside/kIgnoreView give -1, kOutside +1.
  // Its zero level is the staircase boundary (see above), not the sub-pixel one.
  double SignedDistancePx(std::size_t view, const Eigen::Vector2d& pixel) const;
  // The field itself: CV_32F of size (h + 2) x (w + 2); element (y + 1, x + 1) is pixel (x, y);
  // the one-pixel frame holds the policy's value outside the image. Exact everywhere (built on
  // first use; SignedDistancePx and the safe steps read a fixed-point copy that beyond 32 px
  // outside the silhouette is a lower bound, see dense_fields).
  const cv::Mat& SignedDistanceField(std::size_t view) const;
  // The (undistorted) mask used for view `view`, CV_8UC1 0/255.
  const cv::Mat& Mask(std::size_t view) const;

  // Pinhole projection used internally: h = M * X + m gives (u*w, v*w, w) with w the depth.
  const Eigen::Matrix3d& ProjectionRotation(std::size_t view) const;   // K * R
  const Eigen::Vector3d& ProjectionOffset(std::size_t view) const;     // K * t

  // Largest distance s >= 0 such that every point of the segment from `point_world` to
  // `point_world + s * direction` (unit) is outside the silhouette of `view`; 0 when the point
  // is not outside there (or not in front of the camera), +inf when the whole ray is outside.
  // Exact for the segment's projection, conservative by the field's Lipschitz bound.
  double SafeStep(std::size_t view, const Eigen::Vector3d& point_world,
                  const Eigen::Vector3d& direction) const;
  // Largest s >= 0 such that the segment from the point along `direction` (unit) stays below the
  // support plane: 0 when the point is on or above it (or there is none), +inf when the ray
  // never comes up.
  double SupportPlaneSafeStep(const Eigen::Vector3d& point_world, const Eigen::Vector3d& direction) const;
  // Largest s >= 0 such that the segment from the point along `direction` (unit) stays outside
  // the bounding ball: 0 when the point is inside it (or there is none), +inf when the ray
  // misses it.
  double BoundingBallSafeStep(const Eigen::Vector3d& point_world, const Eigen::Vector3d& direction) const;
  // max over views (and the support plane and bounding ball) of SafeStep: a segment outside any
  // one silhouette, below the support plane or outside the ball is outside the hull.
  double SafeStepAll(const Eigen::Vector3d& point_world, const Eigen::Vector3d& direction,
                     std::uint64_t* projections = nullptr) const;

  // Image-space speed: the largest over views of |d pixel / d s| for moving the point along
  // `direction` (pixels per metre). 1 / this is the "pixel-equivalent" length at the point.
  double PixelsPerMetre(const Eigen::Vector3d& point_world, const Eigen::Vector3d& direction) const;

 private:
  friend struct HullAccess;  // internal fast paths (src/hull_internal.h)
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fvg
