#pragma once
// Internal: the data behind VisualHullTest and the inlined hot paths that sphere compression
// uses directly (no per-query virtual or pimpl indirection).
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <new>
#include <type_traits>
#include <utility>
#include <opencv2/core.hpp>
#include <vector>

#include "fvg/core/memory.h"
#include "fvg/recon/visual_hull_test.h"

namespace fvg {

// std::allocator whose resize leaves new elements default-initialised (for arithmetic types:
// unwritten), for buffers that are filled completely right after.
template <class T>
struct DefaultInitAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = DefaultInitAllocator<U>;
  };
  DefaultInitAllocator() = default;
  template <class U>
  DefaultInitAllocator(const DefaultInitAllocator<U>&) noexcept {}
  template <class U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

struct HullView {
  Camera camera;
  int width = 0;
  int height = 0;
  Eigen::Matrix3d M;  // K R
  Eigen::Vector3d m;  // K t
  cv::Mat mask;       // CV_8UC1 0/255, undistorted (in the arena when it fits)
  std::uint8_t frame_value = 255;  // the padded frame: 255 (object) unless kOutside
  cv::Mat phi;        // CV_32F (h+2) x (w+2), frame = policy; exact; empty until SignedDistanceField()
                      // asks for it (the banded construction, signed_field.h, keeps phi_q only)
  // Hot path copy of phi, fixed point (1/16 px, clamped to +-2047 px): half the memory of the
  // float field, so more of the 13 fields stays in cache. Exact inside the silhouette and up
  // to recon_detail::kFieldBandPx outside it; beyond, a 1-Lipschitz lower bound (signed_field.h).
  // The banded construction puts it, the mask, the blurred patches and the outside set in the
  // hull test's TableArena when they fit, else here and in their own matrices; the dense one
  // always there.
  std::vector<std::int16_t, DefaultInitAllocator<std::int16_t>> phi_q;  // every element written when built
  const std::int16_t* phi_data = nullptr;
  int phi_stride = 0;  // elements per row
  TableArena* arena = nullptr;  // the hull test's (Impl::arena), or none
  // A matrix of `size` and `type` in the arena when it fits, else of its own.
  cv::Mat ArenaMat(cv::Size size, int type) const {
    void* p = arena ? arena->Allocate(static_cast<std::size_t>(size.area()) * CV_ELEM_SIZE(type)) : nullptr;
    return p ? cv::Mat(size, type, p) : cv::Mat(size, type);
  }
  // The mask (0/1) blurred, kSubpixel only, CV_32F on padded coordinates like phi, kept on a
  // few padded rectangles (patches) where Classify can read it: the whole padded image in the
  // dense construction; in the banded one the outline's band, as the silhouette's box and strips
  // along the image frame (their bounding box would be the whole image, four times the memory,
  // which a new process pays in page faults). Overlapping patches hold the same values there.
  struct BlurredPatch {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // padded pixels [x0, x1) x [y0, y1)
    const float* data = nullptr;          // element (x0, y0)
    int stride = 0;                       // elements per row
    // Whether it holds padded pixels x..x+1, y..y+1 (a bilinear cell).
    bool HoldsCell(int x, int y) const {
      return static_cast<unsigned>(x - x0) < static_cast<unsigned>(x1 - 1 - x0) &&
             static_cast<unsigned>(y - y0) < static_cast<unsigned>(y1 - 1 - y0);
    }
  };
  std::vector<cv::Mat> blurred_storage;  // one CV_32F matrix per patch (the dense one: `blurred`)
  std::vector<BlurredPatch> blurred_patches;  // the largest first
  cv::Mat blurred;  // the dense construction's whole blurred image (empty in the banded one)
  BlurredPatch blurred_main;  // a copy of the largest (the silhouette's), tried first
  // The patch that holds padded pixels x..x+1, y..y+1 (a bilinear cell), or nullptr.
  const BlurredPatch* BlurredCellPatch(int x, int y) const {
    return blurred_main.HoldsCell(x, y) ? &blurred_main : OtherBlurredCellPatch(x, y);
  }
  // The same among the other patches (out of line: it keeps Classify small enough to inline).
  const BlurredPatch* OtherBlurredCellPatch(int x, int y) const;
  double margin_out = 0.0;  // phi > margin_out: certainly outside (kSubpixel)
  double margin_in = 0.0;   // phi < -margin_in: certainly inside (kSubpixel)
  // Polar-table support (sphere compression; see visual_hull_test.cpp): every point the test
  // classifies inside lies in the union of the unit pixel squares of a set S', every point
  // classified outside in that of a set T' (outside_set). boundary_px / background_boundary_px:
  // the pixels (x, y pairs) of S' / T' with a 4-neighbour in the image not in the set (S':
  // also those on the image edge).
  std::vector<float> boundary_px;
  std::vector<float> background_boundary_px;
  // T' over the image rectangle outside_set_box (CV_8UC1, non-zero: in T'); beyond that box
  // T' is the background (mask == 0), see InOutsideSet.
  cv::Mat outside_set;
  cv::Rect outside_set_box;
  bool InOutsideSet(int x, int y) const {
    if (outside_set_box.contains(cv::Point(x, y)))
      return outside_set.at<std::uint8_t>(y - outside_set_box.y, x - outside_set_box.x) != 0;
    return mask.at<std::uint8_t>(y, x) == 0;
  }
  // kSubpixel: centres (image pixels) of the 1/kContourSubdivision pixel sub-cells
  // that the classification boundary (the iso-0.5 line of the bilinear blurred mask) may cross;
  // every boundary point lies within kContourPad of one. Tighter polar tables than the outline
  // pixels (about 0.2 px instead of about 2 px).
  static constexpr int kContourSubdivision = 4;
  static constexpr double kContourPad = 0.70710678118654752 / kContourSubdivision + 1e-4;  // + float rounding
  std::vector<float> contour_x, contour_y;
  std::vector<float> edge_px;  // pixels of S' on the image edge (x, y pairs)
};

struct VisualHullTest::Impl {
  VisualHullTestOptions options;
  std::shared_ptr<TableArena> arena;  // the views' large tables (banded construction)
  std::mutex float_field_mutex;  // SignedDistanceField() builds HullView::phi on first use
  std::vector<HullView> views;
  bool subpixel = true;
  // Support plane n.x + d >= 0 (options.support_plane); has_plane false: none.
  bool has_plane = false;
  Eigen::Vector3d plane_normal = Eigen::Vector3d::UnitZ();
  double plane_offset = 0.0;

  // Bounding ball (options.bounding_ball); has_ball false: none.
  bool has_ball = false;
  Eigen::Vector3d ball_center = Eigen::Vector3d::Zero();
  double ball_radius = 0.0;

  bool AbovePlane(const Eigen::Vector3d& x) const { return !has_plane || plane_normal.dot(x) + plane_offset >= 0.0; }
  bool InBall(const Eigen::Vector3d& x) const {
    return !has_ball || (x - ball_center).squaredNorm() <= ball_radius * ball_radius;
  }
  bool WithinBounds(const Eigen::Vector3d& x) const { return AbovePlane(x) && InBall(x); }
  // Distance from `from` (inside the ball) along `dir` (unit) to the ball's surface; +inf
  // without a ball.
  double BallExit(const Eigen::Vector3d& from, const Eigen::Vector3d& dir) const {
    if (!has_ball) return std::numeric_limits<double>::infinity();
    const Eigen::Vector3d w = from - ball_center;
    const double b = w.dot(dir);
    const double c = w.squaredNorm() - ball_radius * ball_radius;  // <= 0 inside
    return -b + std::sqrt(std::max(0.0, b * b - c));
  }

  // Classifies a homogeneous image point h = M X + m (h.z = depth) in view v; *phi gets the
  // signed distance (pixels) when the result is kInside/kOutside.
  // Always inlined: it is the innermost call of every march and carve.
  [[gnu::always_inline]] ViewTest Classify(const HullView& view, const Eigen::Vector3d& h, double* phi) const {
    if (!(h.z() > 1e-12)) return ViewTest::kBehind;
    const double inv = 1.0 / h.z();
    const double u = h.x() * inv;
    const double v = h.y() * inv;
    // InImage, written out: through the helper GCC allocates the callers' hot loops' registers
    // worse (callgrind: ContainsFrom and the carve's Evaluate 3 % more instructions).
    if (!(u >= -0.5 && u < view.width - 0.5 && v >= -0.5 && v < view.height - 0.5)) return ViewTest::kOutsideImage;
    return ClassifyInImage(view, u, v, phi);
  }
  // Whether image point (u, v) lies in the view's image (pixel centres at integers).
  [[gnu::always_inline]] static bool InImage(const HullView& view, double u, double v) {
    return u >= -0.5 && u < view.width - 0.5 && v >= -0.5 && v < view.height - 0.5;
  }
  // kSubpixel: the bilinear phi (pixels) in padded cell (x0, y0) at offsets (fx, fy).
  [[gnu::always_inline]] static double PhiAt(const HullView& view, int x0, int y0, double fx, double fy) {
    const std::int16_t* row0 = view.phi_data + (static_cast<std::ptrdiff_t>(y0) * view.phi_stride + x0);
    const std::int16_t* row1 = row0 + view.phi_stride;
    const double a = row0[0] + fx * (row0[1] - row0[0]);
    const double b = row1[0] + fx * (row1[1] - row1[0]);
    return (a + fy * (b - a)) * (1.0 / 16.0);
  }
  // kSubpixel: the bilinear phi (pixels) at an image point (u, v) in the image, as
  // ClassifyInImage reports it, without classifying.
  [[gnu::always_inline]] double PhiInImage(const HullView& view, double u, double v) const {
    const double x = u + 1.0, y = v + 1.0;  // padded field coordinates
    const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);  // x, y >= 0.5: truncation is floor
    return PhiAt(view, x0, y0, x - x0, y - y0);
  }
  // Classify for an image point (u, v) of the (undistorted) view that lies in the image
  // (InImage).
  [[gnu::always_inline]] ViewTest ClassifyInImage(const HullView& view, double u, double v, double* phi) const {
    const double x = u + 1.0;  // padded field coordinates
    const double y = v + 1.0;
    if (subpixel) {
      const int x0 = static_cast<int>(x);  // x >= 0.5 so truncation is floor
      const int y0 = static_cast<int>(y);
      const double fx = x - x0;
      const double fy = y - y0;
      const double value = PhiAt(view, x0, y0, fx, fy);
      if (phi) *phi = value;
      if (value > view.margin_out) return ViewTest::kOutside;
      if (value < -view.margin_in) return ViewTest::kInside;
      // The band's patches hold every cell that the margins leave undecided (the fallback to
      // the sign of phi is for a cell outside them, which the construction does not leave).
      const HullView::BlurredPatch* patch = view.BlurredCellPatch(x0, y0);
      if (!patch) return value <= 0.0 ? ViewTest::kInside : ViewTest::kOutside;
      const float* b0 = patch->data + (static_cast<std::ptrdiff_t>(y0 - patch->y0) * patch->stride + (x0 - patch->x0));
      const float* b1 = b0 + patch->stride;
      const double ba = b0[0] + fx * (b0[1] - b0[0]);
      const double bb = b1[0] + fx * (b1[1] - b1[0]);
      return ba + fy * (bb - ba) >= 0.5 ? ViewTest::kInside : ViewTest::kOutside;
    }
    const int xi = static_cast<int>(x + 0.5);
    const int yi = static_cast<int>(y + 0.5);
    const double value = view.phi_data[static_cast<std::ptrdiff_t>(yi) * view.phi_stride + xi] * (1.0 / 16.0);
    if (phi) *phi = value;
    return value <= 0.0 ? ViewTest::kInside : ViewTest::kOutside;
  }

  // VisualHullTest::Contains with the views tried from *first on (wrapping around; from view 0
  // without `first`); *first is set to the view that rejects the point. Whether a point is
  // inside does not depend on the order of the views, and neighbouring points are mostly
  // rejected by the same view. `projections` counts the views tested.
  bool ContainsFrom(const Eigen::Vector3d& x, std::size_t* first, std::uint64_t* projections) const {
    if (!WithinBounds(x)) return false;
    const std::size_t n = views.size();
    const std::size_t start = first ? *first : 0;
    std::uint64_t tested = 0;
    bool seen = false;
    bool inside = true;
    for (std::size_t j = 0; j < n; ++j) {
      const std::size_t k = start + j < n ? start + j : start + j - n;
      const HullView& v = views[k];
      ++tested;
      const ViewTest t = Classify(v, v.M * x + v.m, nullptr);
      if (!CountsAsInside(t)) {
        if (first) *first = k;
        inside = false;
        break;
      }
      seen = seen || t == ViewTest::kInside;
    }
    if (projections) *projections += tested;
    return inside && (seen || options.outside_image != OutsideImagePolicy::kIgnoreView);
  }

  bool CountsAsInside(ViewTest t) const {
    switch (t) {
      case ViewTest::kInside: return true;
      case ViewTest::kOutside: return false;
      case ViewTest::kBehind: return options.outside_image == OutsideImagePolicy::kIgnoreView;
      case ViewTest::kOutsideImage: return options.outside_image != OutsideImagePolicy::kOutside;
    }
    return false;
  }

  // How far (pixels) the projection of an outside point with field value phi may move and stay
  // outside: bilinear phi is sqrt(2)-Lipschitz and phi > margin_out means outside (kSubpixel);
  // with nearest-pixel tests both ends may round by up to sqrt(2)/2 each, while the exact
  // distance field itself is 1-Lipschitz.
  // `beyond`: how far phi lies past the level that decides the class (phi for an outside point,
  // -phi for an inside one); `margin`: that class's margin (kSubpixel).
  static double SafeDistanceBeyond(bool subpixel, double beyond, double margin) {
    constexpr double kInvSqrt2 = 0.70710678118654752;
    // Fixed-point samples differ by at most 1 + 1/16 per pixel.
    return subpixel ? (beyond - margin) * kInvSqrt2 * (16.0 / 17.0) * (1.0 - 1e-9) : beyond - 0.9143 - 1.0 / 16.0;
  }
  static double SafeImageDistance(const HullView& view, bool subpixel, double phi) {
    return SafeDistanceBeyond(subpixel, phi, view.margin_out);
  }
  double SafeImageDistance(const HullView& view, double phi) const { return SafeImageDistance(view, subpixel, phi); }
  // The same for an inside point (phi < 0): how far its projection may move and stay inside.
  double SafeInsideImageDistance(const HullView& view, double phi) const {
    return SafeDistanceBeyond(subpixel, -phi, view.margin_in);
  }

  // Safe distance along a homogeneous segment h0 + s h1 (s >= 0) for a projection allowed to
  // move by d pixels: the largest s whose projection moved at most d.
  // pi(s) - pi(0) = s * q / (h0z (h0z + s h1z)), q = h1xy h0z - h0xy h1z: |q|, which the safe
  // step and the image speed share (a caller that needs both computes it once).
  static double ImageOffsetNorm(const Eigen::Vector3d& h0, const Eigen::Vector3d& h1) {
    const double qx = h1.x() * h0.z() - h0.x() * h1.z();
    const double qy = h1.y() * h0.z() - h0.y() * h1.z();
    return std::sqrt(qx * qx + qy * qy);
  }
  // The same with |q| given (ImageOffsetNorm(h0, h1)).
  static double SafeStepFromImageDistance(const Eigen::Vector3d& h0, const Eigen::Vector3d& h1, double d,
                                          double q_norm) {
    if (!(d > 0.0)) return 0.0;
    const double omega = q_norm / h0.z();
    const double denom = omega - d * h1.z();
    if (!(denom > 0.0)) return std::numeric_limits<double>::infinity();
    return d * h0.z() / denom;
  }
  static double SafeStepFromImageDistance(const Eigen::Vector3d& h0, const Eigen::Vector3d& h1, double d) {
    if (!(d > 0.0)) return 0.0;
    return SafeStepFromImageDistance(h0, h1, d, ImageOffsetNorm(h0, h1));
  }

  // |d pi / ds| at s = 0 (pixels per unit of s); ImageSpeedFromOffset with |q| given.
  static double ImageSpeedFromOffset(const Eigen::Vector3d& h0, double q_norm) { return q_norm / (h0.z() * h0.z()); }
  static double ImageSpeed(const Eigen::Vector3d& h0, const Eigen::Vector3d& h1) {
    return ImageSpeedFromOffset(h0, ImageOffsetNorm(h0, h1));
  }
};

struct HullAccess {
  using Impl = VisualHullTest::Impl;
  static const VisualHullTest::Impl& Get(const VisualHullTest& hull) { return *hull.impl_; }
};

}  // namespace fvg
