#include "fvg/recon/sphere_compression.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "fvg/core/error.h"
#include "fvg/core/limits.h"
#include "fvg/core/progress.h"
#include "fvg/recon/sphere_grid.h"
#include "hull_internal.h"

namespace fvg {

CompressionMode ParseCompressionMode(const std::string& text) {
  if (text == "sphere-paper" || text == "paper") return CompressionMode::kPaper;
  if (text == "sphere" || text == "fast") return CompressionMode::kFast;
  throw Error("unknown sphere compression mode '" + text + "' (expected sphere or sphere-paper)");
}

std::string ToString(CompressionMode mode) { return mode == CompressionMode::kPaper ? "sphere-paper" : "sphere"; }

std::string ToString(CompressionTermination t) {
  switch (t) {
    case CompressionTermination::kRunning: return "running";
    case CompressionTermination::kAllFixedOrLost: return "all points fixed or lost";
    case CompressionTermination::kMaxIterations: return "maximum number of iterations reached";
  }
  return "?";
}

bool SphereCompressionOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (grid_resolution == 0 && ns <= 0) return fail("ns must be positive");
  if (grid_resolution != 0 && (grid_resolution < 2 || grid_resolution > 4096))
    return fail("grid_resolution must be 0 or in [2, 4096]");
  const double points = grid_resolution > 0 ? 6.0 * grid_resolution * grid_resolution : ns;
  if (!limits::kSpherePoints.Allows(points)) return fail("ns: " + limits::kSpherePoints.Message(points));
  if (steps < 1) return fail("steps must be >= 1");
  if (rays_per_step < 0) return fail("rays_per_step must be >= 0");
  // Below 1e-4 px a bisection bracket nears the spacing of doubles along the ray.
  if (!(tolerance_px >= kMinTolerancePx && tolerance_px <= kMaxTolerancePx))
    return fail("tolerance_px must lie in [" + std::to_string(kMinTolerancePx) + ", " +
                std::to_string(static_cast<int>(kMaxTolerancePx)) + "] pixels");
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  return true;
}

// Polar tables of one silhouette around the image of the centre c, per pseudo-angle bin k:
//  - rmax[k] bounds the distance from c's image of every image point that the hull test can
//    classify inside (directions in bin k): beyond it the view certifies "outside";
//  - rmin[k]: every image point closer than it (direction in bin k) is classified inside.
// Built from disks that cover the classification boundary, filled into every bin their
// directions reach. kSubpixel: the boundary's 1/4-pixel sub-cells (HullView::contour_x/y,
// radius sqrt(2)/8): walking outward from an inside point, or inward from c's image, along a
// direction, the class changes only on the boundary, or where the walk leaves the image (S'
// pixels on the image edge, radius 0.75); the tables are then within about 0.2 px of the
// boundary. kPixel: the outline pixels of the unions of pixel squares S' and T'
// (HullView::boundary_px / background_boundary_px, radius 0.75), within about 2 px. Valid in
// the image shrunk by 2 px (the frame outside the image may count as object); rmin needs c's
// image inside the silhouette and away from every disk.
// Builds of the vectorised loops for newer CPUs, picked at load time (glibc ifunc); none under
// the sanitizers, whose run-time starts after ifunc resolution.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__SANITIZE_THREAD__) && \
    !defined(__SANITIZE_ADDRESS__)
#define FVG_CLONES_V4_V3 __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#define FVG_CLONES_V3 __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define FVG_CLONES_V4_V3
#define FVG_CLONES_V3
#endif

constexpr int kPolarBins = 1024;  // a power of two (cyclic indices by masking)
// A table band (rmin, rmax) this narrow (px) has the boundary right at t_hi (SolveRay).
constexpr double kNarrowBandPx = 1.5;

struct PolarTable {
  bool valid = false;     // c in front of the camera and its image inside the certified rectangle
  Eigen::Vector3d hc;     // M c + m
  double cx = 0, cy = 0;  // image of c
  double r_rect = 0;      // distance from c's image to the certified rectangle's edge
  std::vector<float> r;   // per bin: rmin, rmax
  std::vector<float> r2;  // per bin: rmin^2, rmax^2 (rounded outward)
  double r_rect2 = 0;     // r_rect^2 (rounded inward)
  // per bin, for the block pass: 1 / rmin rounded up, 1 / rmax rounded down (+inf for 0),
  // side by side so that the gather is one 8-byte load
  struct InverseRadii {
    float inv_rmin, inv_rmax;
  };
  std::vector<InverseRadii> inv_r;
};

// Monotone in the angle of (x, y), in [0, 4); no trigonometry.
inline double PseudoAngle(double x, double y) {
  const double a = std::abs(x) + std::abs(y);
  if (!(a > 0.0)) return 0.0;
  const double p = x / a;
  return y < 0.0 ? 3.0 + p : 1.0 - p;
}
inline int PolarBin(double x, double y) {
  const int k = static_cast<int>(PseudoAngle(x, y) * (kPolarBins / 4.0));
  return std::clamp(k, 0, kPolarBins - 1);
}

// Calls fill(bin) for every bin that directions to the disk (centre d from c's image, radius
// pad) can fall in; returns false when the disk holds c's image (every direction).
template <typename Fill>
bool ForDiskBins(double dx, double dy, double rho, double pad, Fill&& fill) {
  if (rho <= pad * 1.001 + 1e-9) return false;
  // Directions of the two tangents (rotations of d by -+asin(pad / rho)).
  const double s = pad / rho;
  const double c = std::sqrt(1.0 - s * s);
  const int lo = PolarBin(dx * c + dy * s, -dx * s + dy * c) - 1;
  int hi = PolarBin(dx * c - dy * s, dx * s + dy * c) + 1;
  if (hi < lo) hi += kPolarBins;
  for (int k = lo; k <= hi; ++k) fill((k + kPolarBins) % kPolarBins);
  return true;
}

FVG_CLONES_V3 void BuildPolarTable(const HullView& view, bool subpixel, const Eigen::Vector3d& center,
                                   PolarTable* table) {
  table->hc = view.M * center + view.m;
  table->valid = false;
  if (!(table->hc.z() > 1e-12)) return;
  table->cx = table->hc.x() / table->hc.z();
  table->cy = table->hc.y() / table->hc.z();
  // The first point of a union of unit squares along a direction lies on an outline pixel's
  // square, within sqrt(2)/2 of its centre; the rectangle keeps the frame's cells out.
  const double pad_out = 0.75;
  const double pad_in = 0.75;
  const double pad = 2.0;
  table->r_rect = std::min({table->cx - (pad - 0.5), view.width - 0.5 - pad - table->cx, table->cy - (pad - 0.5),
                            view.height - 0.5 - pad - table->cy});
  if (!(table->r_rect > 0.0)) return;
  table->valid = true;
  table->r.resize(2 * kPolarBins);
  float* r = table->r.data();
  for (int k = 0; k < kPolarBins; ++k) {
    r[2 * k] = static_cast<float>(table->r_rect * (1.0 - 1e-6));
    r[2 * k + 1] = 0.0f;
  }
  const int px = static_cast<int>(std::lround(table->cx));
  const int py = static_cast<int>(std::lround(table->cy));
  // Inner extent: only when c's image is an object pixel away from every item of the outline.
  bool inner = !view.InOutsideSet(px, py);
  auto fill_outer = [&](double dx, double dy, double item_pad) {
    const double rho = std::sqrt(dx * dx + dy * dy);
    const float value = static_cast<float>((rho + item_pad) * (1.0 + 1e-6) + 1e-3);
    auto fill = [&](int k) { r[2 * k + 1] = std::max(r[2 * k + 1], value); };
    if (!ForDiskBins(dx, dy, rho, item_pad, fill))
      for (int k = 0; k < kPolarBins; ++k) fill(k);
  };
  auto fill_inner = [&](double dx, double dy, double item_pad) {
    const double rho = std::sqrt(dx * dx + dy * dy);
    const float value = static_cast<float>(std::max(0.0, (rho - item_pad) * (1.0 - 1e-6) - 1e-3));
    inner = ForDiskBins(dx, dy, rho, item_pad, [&](int k) { r[2 * k] = std::min(r[2 * k], value); }) && inner;
  };
  if (subpixel) {
    // The boundary's sub-cells (HullView::contour_x/y) bound both extents, plus the S' pixels
    // on the image edge the outer one. Far items (their disk within one bin's angle) take the
    // bins around their centre's from a vectorised pass; near ones the exact disk bins.
    const std::size_t n = view.contour_x.size();
    thread_local std::vector<float> rho_scratch;
    thread_local std::vector<int> bin_scratch;
    rho_scratch.resize(n);
    bin_scratch.resize(n);
    const float* __restrict xs = view.contour_x.data();
    const float* __restrict ys = view.contour_y.data();
    float* __restrict rhos = rho_scratch.data();
    int* __restrict bins = bin_scratch.data();
    const float cx = static_cast<float>(table->cx), cy = static_cast<float>(table->cy);
    for (std::size_t j = 0; j < n; ++j) {
      const float dx = xs[j] - cx, dy = ys[j] - cy;
      rhos[j] = std::sqrt(dx * dx + dy * dy);
      const float sum = std::abs(dx) + std::abs(dy);
      const float ratio = dx / (sum > 0.0f ? sum : 1.0f);
      const float pseudo = dy < 0.0f ? 3.0f + ratio : 1.0f - ratio;
      bins[j] = static_cast<int>(std::min(std::max(pseudo * (kPolarBins / 4.0f), 0.0f), kPolarBins - 1.0f));
    }
    // A disk of radius pad at distance rho spans asin(pad / rho) <= 0.9 / B rad when
    // rho >= B pad / 0.9 (+ margin), B = kPolarBins / 4; the pseudo-angle moves no faster than
    // the angle and a bin is 1/B of it, so the disk's bins are within 0.9 bins of its centre's
    // pseudo-angle, i.e. one bin either side of the centre's bin even with the float rounding
    // (~1e-3 bins).
    constexpr double kPad = HullView::kContourPad;
    constexpr float kFar = static_cast<float>(kPolarBins / 4.0 * kPad / 0.9 * 1.01 + 1.0);
    // Far items go into their own bin first; the one-bin spread is one pass over the bins.
    thread_local std::vector<float> far_scratch;
    far_scratch.assign(2 * kPolarBins, 0.0f);
    float* far_r = far_scratch.data();  // per bin: min rho - pad (starts at r_rect), max rho + pad
    for (int k = 0; k < kPolarBins; ++k) far_r[2 * k] = r[2 * k];
    // Consecutive items (sub-cells of neighbouring pixels) mostly fall in the same bin: keep the
    // current bin's extremes in registers and write them back when the bin changes (a chain of
    // read-modify-writes through memory was most of the set-up's time).
    int current = -1;
    float current_min = 0.0f, current_max = 0.0f;
    auto flush = [&] {
      if (current < 0) return;
      far_r[2 * current] = std::min(far_r[2 * current], current_min);
      far_r[2 * current + 1] = std::max(far_r[2 * current + 1], current_max);
    };
    for (std::size_t j = 0; j < n; ++j) {
      if (rhos[j] >= kFar) {
        const float rho = rhos[j];
        const float outer = (rho + static_cast<float>(kPad)) * (1.0f + 1e-6f) + 2e-3f;
        const float inner_value = std::max(0.0f, (rho - static_cast<float>(kPad)) * (1.0f - 1e-6f) - 2e-3f);
        if (bins[j] != current) {
          flush();
          current = bins[j];
          current_min = inner_value;
          current_max = outer;
        } else {
          current_min = std::min(current_min, inner_value);
          current_max = std::max(current_max, outer);
        }
      } else {
        const double dx = xs[j] - table->cx, dy = ys[j] - table->cy;
        fill_outer(dx, dy, kPad);
        fill_inner(dx, dy, kPad);
      }
    }
    flush();
    // The one-bin spread (cyclic; the interior loop vectorises, the two ends wrap).
    auto spread = [&](int k, int lo, int hi) {
      r[2 * k] = std::min(std::min(r[2 * k], far_r[2 * lo]), std::min(far_r[2 * k], far_r[2 * hi]));
      r[2 * k + 1] = std::max(std::max(r[2 * k + 1], far_r[2 * lo + 1]), std::max(far_r[2 * k + 1], far_r[2 * hi + 1]));
    };
    spread(0, kPolarBins - 1, 1);
    for (int k = 1; k + 1 < kPolarBins; ++k) spread(k, k - 1, k + 1);
    spread(kPolarBins - 1, kPolarBins - 2, 0);
    for (std::size_t j = 0; j + 1 < view.edge_px.size(); j += 2)
      fill_outer(view.edge_px[j] - table->cx, view.edge_px[j + 1] - table->cy, pad_out);
  } else {
    // kPixel: disks around the outline pixels of S' (outer) and T' (inner).
    for (std::size_t j = 0; j + 1 < view.boundary_px.size(); j += 2)
      fill_outer(view.boundary_px[j] - table->cx, view.boundary_px[j + 1] - table->cy, pad_out);
    for (std::size_t j = 0; j + 1 < view.background_boundary_px.size() && inner; j += 2)
      fill_inner(view.background_boundary_px[j] - table->cx, view.background_boundary_px[j + 1] - table->cy, pad_in);
  }
  if (!inner)
    for (int k = 0; k < kPolarBins; ++k) r[2 * k] = 0.0f;
  table->r2.resize(2 * kPolarBins);
  for (int k = 0; k < kPolarBins; ++k) {
    const double rmin = r[2 * k], rmax = r[2 * k + 1];
    table->r2[2 * k] = static_cast<float>(rmin * rmin * (1.0 - 1e-6));
    table->r2[2 * k + 1] = static_cast<float>(rmax * rmax * (1.0 + 1e-6));
  }
  table->r_rect2 = table->r_rect * table->r_rect * (1.0 - 1e-9);
  table->inv_r.resize(kPolarBins);
  // In float (a division is exact to 6e-8, well inside the 1e-6 rounding); division by a safe
  // denominator and a select, so that the loop vectorises.
  const float inf = std::numeric_limits<float>::infinity();
  for (int k = 0; k < kPolarBins; ++k) {
    const float rmin = r[2 * k], rmax = r[2 * k + 1];
    const float inv_min = 1.0f / (rmin > 0.0f ? rmin : 1.0f) * (1.0f + 1e-6f);
    const float inv_max = 1.0f / (rmax > 0.0f ? rmax : 1.0f) * (1.0f - 1e-6f);
    table->inv_r[k].inv_rmin = rmin > 0.0f ? inv_min : inf;
    table->inv_r[k].inv_rmax = rmax > 0.0f ? inv_max : inf;
  }
}

struct SphereCompression::Impl {
  std::shared_ptr<const VisualHullTest> hull_owner;
  const HullAccess::Impl* hull = nullptr;
  SphereCompressionOptions options;
  Eigen::Vector3d center;
  double radius = 0;
  std::shared_ptr<const SurfaceTopology> topology;
  int num_views = 0;

  // Per point.
  std::vector<Eigen::Vector3d> positions;
  std::vector<PointState> states;
  std::vector<double> t;        // distance from the centre (current position)
  std::vector<double> fine;     // paper: fine step after the first entry
  std::vector<int> rejecter;    // paper: view that last showed the point outside (tested first)
  bool ignore_unseen = false;  // kIgnoreView: a point no view sees inside its image is outside
  // Fast mode.
  std::vector<PolarTable> tables;  // per view (also holds M_v c + m_v)
  std::vector<double> view_rows;   // per view M_v row-major (9 doubles)
  int hint_view = 0;               // view that rejected the previous ray last (tested first)
  double speed_hint = 0;           // largest image speed (px / m) at the previous ray's crossing
  std::size_t next_ray = 0;        // rays [0, next_ray) are solved
  // Ray blocks (fast mode): every view's polar-table bounds for kBlock rays at once, in plain
  // loops over the rays that the compiler vectorises (structure of arrays).
  static constexpr int kBlock = 128;
  struct ViewCoefficients {  // q = A u (image direction of ray u), b = B . u, a = hc.z^2
    float ax[3], ay[3], bz[3];
    float a = 0, inv_a = 0;
    // Bounds of the float rounding of q (each component) and of b for a unit u, and the
    // smallest |q| whose image direction is known to 1e-4 rad (smaller: not certified).
    float q_error = 0, b_error = 0, q_min = 0;
    bool valid = false;
  };
  std::vector<ViewCoefficients> coefficients;
  std::uint64_t all_views = 0;  // bit v set for every view
  // The block pass works in float (8 lanes with AVX2): every certificate is moved toward "not
  // certified" by more than the rounding (bounded per view), SolveRay redoes its own tests in
  // double.
  struct RayBlock {
    float ux[kBlock], uy[kBlock], uz[kBlock];
    double t0[kBlock];             // start (the sphere, or where the ray comes up through the plane)
    float t0f[kBlock];             // t0 rounded down
    double t_hi[kBlock];           // (t_hi, t0] is certified outside (by one view's table)
    int decider[kBlock];           // that view (-1: none, t_hi = t0)
    std::uint64_t active[kBlock];  // views not certified inside over (0, t_hi]
    float speed2[kBlock];          // max over views of the squared image speed at t_hi
    float s_best[kBlock];          // 1 / t_hi while the views are scanned
    float s_lo[kBlock], t_hif[kBlock];  // 1 / t_hi (rounded down), t_hi
    // per view (view-major): certified inside for 1 / t > sigma_in (NaN: never); |q|; b
    std::vector<float> sigma_in, qn, b;
    std::vector<int> bins;  // per view (view-major): polar-table bin (-1: no table)
    PolarTable::InverseRadii inv_r[kBlock];
  };
  RayBlock block_data;

  double paper_min_step = 0;  // floor of the paper's coarse step (lost points must reach c)
  int iteration = 0;
  std::size_t active = 0;
  SphereCompressionSummary summary;

  Eigen::Vector3d PointAt(std::size_t i, double ti) const { return center + ti * topology->directions[i]; }

  // Inside every silhouette? Tests the view that rejected the point last first and remembers the new rejecter.
  bool Inside(std::size_t i, const Eigen::Vector3d& p) {
    if (!hull->WithinBounds(p)) return false;  // below the support plane or outside the ball: no view needed
    const int first = rejecter[i];
    bool seen = false;
    for (int k = 0; k < num_views; ++k) {
      const int v = (first + k) % num_views;
      const HullView& view = hull->views[v];
      ++summary.projections_tested;
      const ViewTest r = hull->Classify(view, view.M * p + view.m, nullptr);
      if (!hull->CountsAsInside(r)) {
        rejecter[i] = v;
        return false;
      }
      seen = seen || r == ViewTest::kInside;
    }
    return seen || !ignore_unseen;
  }

  void Fix(std::size_t i, double ti) {
    t[i] = ti;
    positions[i] = PointAt(i, ti);
    states[i] = PointState::kFixed;
    --active;
    ++summary.points_fixed;
  }
  void Lose(std::size_t i) {
    t[i] = 0.0;
    positions[i] = center;
    states[i] = PointState::kLost;
    --active;
    ++summary.points_lost;
  }

  void PaperMove(std::size_t i) {
    if (states[i] == PointState::kMoving) {
      const double step = std::max(t[i] / options.steps, paper_min_step);
      const double next = t[i] - step;
      if (next <= 0.0) return Lose(i);
      if (Inside(i, PointAt(i, next))) {
        // First entry: back one step (stay at t) and continue with the fine step.
        const Eigen::Vector3d p = PointAt(i, t[i]);
        const Eigen::Vector3d toward = -topology->directions[i];
        double pixels_per_metre = 0;
        for (const HullView& view : hull->views) {
          const Eigen::Vector3d h0 = view.M * p + view.m;
          if (h0.z() > 1e-12) pixels_per_metre = std::max(pixels_per_metre, HullAccess::Impl::ImageSpeed(h0, view.M * toward));
        }
        fine[i] = pixels_per_metre > 0 ? options.tolerance_px / pixels_per_metre : paper_min_step;
        if (fine[i] >= step) return Fix(i, next);  // the coarse step was already fine enough
        states[i] = PointState::kEntered;
      } else {
        t[i] = next;
        positions[i] = PointAt(i, next);
      }
    } else {  // kEntered: fine steps until the second entry
      const double next = t[i] - fine[i];
      if (next <= 0.0) return Lose(i);
      if (Inside(i, PointAt(i, next))) return Fix(i, next);
      t[i] = next;
      positions[i] = PointAt(i, next);
    }
  }

  // ---- Fast mode: each ray solved in one go (see the header and docs/reconstruction.md) ----

  // Ray c + t u in view v with its polar tables: the image of the point minus the image of c is
  // t q / (hc.z (hc.z + t hu.z)), a fixed direction q at distance r(t) = t |q| / (a + t b),
  // increasing with t (a = hc.z^2, b = hc.z hu.z). Tests are division-free comparisons of r(t).
  // Squared radii avoid square roots: r(t) < R <=> t^2 |q|^2 < R^2 (a + t b)^2 for a + t b > 0.
  struct RayView {
    double qn2, a, b;           // |q|^2, hc.z^2, hc.z hu.z
    double rmin2, rmax2, rect2;  // squared table radii (rect2 < 0: no table)
    bool Inside(double t) const {  // certified inside
      const double depth = a + t * b;
      return depth > 0.0 && t * t * qn2 < rmin2 * depth * depth;
    }
    bool Outside(double t) const {  // certified outside (beyond rmax, inside the rectangle)
      const double depth = a + t * b;
      const double lhs = t * t * qn2;
      const double d2 = depth * depth;
      return depth > 0.0 && lhs > rmax2 * d2 && lhs <= rect2 * d2;
    }
    double OutsideFrom() const {  // smallest t with r(t) = rmax (when Outside(t) for some t)
      const double rmax = std::sqrt(rmax2);
      return rmax * a / (std::sqrt(qn2) - rmax * b) * (1.0 + 1e-12);
    }
    double Speed2(double t) const {  // |d image / d t|^2 (pixels per metre, squared)
      const double depth = a + t * b;
      const double d2 = depth * depth;
      return qn2 * a * a / (d2 * d2);
    }
  };
  // Per block of rays [begin, end), from every view's polar table: per ray, the lowest t_hi
  // such that one view (the decider) certifies all of (t_hi, t0] outside, the views that
  // certify the whole ray inside up to t_hi (inactive: SolveRay never looks at them), and the
  // largest image speed at t_hi. Plain loops over the block's rays, one view at a time,
  // without branches: the compiler vectorises them, and target_clones adds AVX-512 and
  // AVX2/FMA builds of this function, picked at load time where the CPU has them (the
  // project's flags stay generic x86-64).
  FVG_CLONES_V4_V3 void PrepareBlock(std::size_t begin, std::size_t end) {
    RayBlock& blk = block_data;
    const int n = static_cast<int>(end - begin);
    const int nv = num_views;
    blk.sigma_in.resize(static_cast<std::size_t>(nv) * kBlock);
    blk.qn.resize(static_cast<std::size_t>(nv) * kBlock);
    blk.b.resize(static_cast<std::size_t>(nv) * kBlock);
    blk.bins.resize(static_cast<std::size_t>(nv) * kBlock);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (int j = 0; j < n; ++j) {
      const Eigen::Vector3d& u = topology->directions[begin + j];
      blk.ux[j] = static_cast<float>(u.x());
      blk.uy[j] = static_cast<float>(u.y());
      blk.uz[j] = static_cast<float>(u.z());
      double t_start = t[begin + j];
      if (hull->has_plane) {
        // Below the support plane is outside: start where the ray comes up through it (the
        // centre is above it, so everything nearer the centre is above too).
        const double rise = hull->plane_normal.dot(u);
        const double height_c = hull->plane_normal.dot(center) + hull->plane_offset;
        if (rise < 0.0 && t_start * -rise > height_c) t_start = height_c / -rise;
      }
      // Outside the bounding ball is outside too: start where the ray leaves it (the centre is
      // inside it).
      if (hull->has_ball) t_start = std::min(t_start, hull->BallExit(center, u));
      blk.t0[j] = t_start;
      blk.t0f[j] = static_cast<float>(t_start * (1.0 - 1e-6));
      blk.s_best[j] = 0.0f;
      blk.decider[j] = -1;
      blk.active[j] = 0;
      blk.speed2[j] = 0.0f;
    }
    const float* __restrict ux = blk.ux;
    const float* __restrict uy = blk.uy;
    const float* __restrict uz = blk.uz;
    for (int v = 0; v < nv; ++v) {
      const ViewCoefficients& c = coefficients[v];
      float* __restrict sigma_in_view = &blk.sigma_in[static_cast<std::size_t>(v) * kBlock];
      float* __restrict qn = &blk.qn[static_cast<std::size_t>(v) * kBlock];
      float* __restrict bb = &blk.b[static_cast<std::size_t>(v) * kBlock];
      int* __restrict bins = &blk.bins[static_cast<std::size_t>(v) * kBlock];
      if (!c.valid) {  // no table: never certified
        for (int j = 0; j < n; ++j) {
          bins[j] = -1;
          sigma_in_view[j] = nan;
          qn[j] = 0.0f;
          bb[j] = 0.0f;
        }
        continue;
      }
      const float q_min = c.q_min;
      for (int j = 0; j < n; ++j) {
        const float qx = c.ax[0] * ux[j] + c.ax[1] * uy[j] + c.ax[2] * uz[j];
        const float qy = c.ay[0] * ux[j] + c.ay[1] * uy[j] + c.ay[2] * uz[j];
        bb[j] = c.bz[0] * ux[j] + c.bz[1] * uy[j] + c.bz[2] * uz[j];
        const float root = std::sqrt(qx * qx + qy * qy);  // (-fno-math-errno: vectorised)
        // A ray that hardly moves in the image (direction unknown) is not certified.
        qn[j] = root > q_min ? root : 0.0f;
        // PolarBin without branches.
        const float sum = std::abs(qx) + std::abs(qy);
        const float ratio = qx / (sum > 0.0f ? sum : 1.0f);
        const float pseudo = qy < 0.0f ? 3.0f + ratio : 1.0f - ratio;
        const float scaled = std::min(std::max(pseudo * (kPolarBins / 4.0f), 0.0f), kPolarBins - 1.0f);
        bins[j] = root > q_min ? static_cast<int>(scaled) : -1;
      }
      {  // the gather
        const PolarTable::InverseRadii* __restrict table_r = tables[v].inv_r.data();
        PolarTable::InverseRadii* __restrict gathered = blk.inv_r;
        const int* __restrict bin_of = bins;
        for (int j = 0; j < n; ++j) gathered[j] = table_r[bin_of[j] < 0 ? 0 : bin_of[j]];
      }
      summary.table_lookups += static_cast<std::uint64_t>(n);
      const float a = c.a, inv_a = c.inv_a;
      const float q_error = c.q_error, b_error = c.b_error;
      const float r_rect = static_cast<float>(tables[v].r_rect);
      const PolarTable::InverseRadii* __restrict inv_r = blk.inv_r;
      const float* __restrict t0 = blk.t0f;
      float* __restrict s_best = blk.s_best;
      int* __restrict decider = blk.decider;
      for (int j = 0; j < n; ++j) {
        // In s = 1 / t: r(t) = t |q| / (a + t b) < R <=> s > (|q| - R b) / (R a) =: sigma(R),
        // for positive depths (r grows with t while a + t b > 0, and is infinite where it
        // reaches 0). Certified inside for s > sigma(rmin), outside for s < sigma(rmax) (while
        // r <= r_rect). Multiplications only (1 / R from the table); rmin = 0 or rmax = 0 give
        // +inf as they should. |q| and b are taken at the ends of their rounding intervals
        // that make a certificate harder, and each sigma moves by 1e-5 of its terms the same
        // way (float: 6e-8 per operation).
        const float q = qn[j], b = bb[j];
        const float q_hi = q + q_error, q_lo = q - q_error;
        const float b_lo = b - b_error, b_hi = b + b_error;
        const float inv_rmin = inv_r[j].inv_rmin, inv_rmax = inv_r[j].inv_rmax;
        const float sigma_in = (q_hi * inv_rmin - b_lo) * inv_a + 1e-5f * (q_hi * inv_rmin + std::abs(b) + b_error) * inv_a;
        sigma_in_view[j] = q > 0.0f ? sigma_in : nan;
        const float sigma_out = (q_lo * inv_rmax - b_hi) * inv_a - 1e-5f * (q_lo * inv_rmax + std::abs(b) + b_error) * inv_a;
        // (1 / sigma_out, t0] is certified when t0 is in front of the camera and r(t0) <= r_rect.
        const float depth0 = (a + t0[j] * b - t0[j] * b_error) * (1.0f - 1e-5f);
        const bool in_rect = (depth0 > 0.0f) & (t0[j] * q_hi <= r_rect * depth0);
        const bool covers = (q > 0.0f) & in_rect & (sigma_out * t0[j] > 1.0f + 1e-5f) & (sigma_out > s_best[j]);
        s_best[j] = covers ? sigma_out : s_best[j];
        decider[j] = covers ? v : decider[j];
      }
    }
    for (int j = 0; j < n; ++j) {
      // (1 / s_best, t0] is certified; t_hi is rounded up, s_lo down.
      blk.t_hi[j] = blk.decider[j] >= 0 ? 1.0 / blk.s_best[j] * (1.0 + 1e-6) : blk.t0[j];
      blk.t_hif[j] = static_cast<float>(blk.t_hi[j]);
      blk.s_lo[j] = static_cast<float>(1.0 / blk.t_hi[j] * (1.0 - 1e-6));
    }
    for (int v = 0; v < nv; ++v) {
      const float a = coefficients[v].a;
      const float* __restrict sigma_in = &blk.sigma_in[static_cast<std::size_t>(v) * kBlock];
      const float* __restrict qn = &blk.qn[static_cast<std::size_t>(v) * kBlock];
      const float* __restrict bb = &blk.b[static_cast<std::size_t>(v) * kBlock];
      const float* __restrict t_hi = blk.t_hif;
      const float* __restrict s_lo = blk.s_lo;
      float* __restrict speed2 = blk.speed2;
      std::uint64_t* __restrict active = blk.active;
      const std::uint64_t bit = std::uint64_t{1} << v;
      for (int j = 0; j < n; ++j) {
        // Image speed q a / depth^2 at t_hi (the bisection's pixel-equivalent).
        const float depth = a + t_hi[j] * bb[j];
        const float speed_q = qn[j] * a / (depth > 0.0f ? depth * depth : 1.0f);
        const float speed = depth > 0.0f ? speed_q : 0.0f;
        speed2[j] = std::max(speed2[j], speed * speed);
      }
      // Inactive: certified inside for every s >= s_lo, i.e. every t <= t_hi.
      for (int j = 0; j < n; ++j) active[j] |= sigma_in[j] < s_lo[j] ? 0 : bit;
    }
  }

  // Solves ray i (block entry j): from t_hi down, only the block's active views are tested:
  // certified jumps (polar tables, then distance-field safe steps), steps of at least min_step
  // where nothing is certified, then bisection of the entering bracket with only the views
  // that are not certified inside over the whole bracket.
  void SolveRay(std::size_t i, int j) {
    const RayBlock& blk = block_data;
    const Eigen::Vector3d& u = topology->directions[i];
    double hu[64][3];
    RayView rays[64];
    std::uint64_t ready = 0;  // active views set up for this ray (hu, RayView)
    const double ux = u.x(), uy = u.y(), uz = u.z();
    auto setup = [&](int v) {
      if (ready >> v & 1) return;
      ready |= std::uint64_t{1} << v;
      const double* M = &view_rows[9 * v];
      hu[v][0] = M[0] * ux + M[1] * uy + M[2] * uz;
      hu[v][1] = M[3] * ux + M[4] * uy + M[5] * uz;
      hu[v][2] = M[6] * ux + M[7] * uy + M[8] * uz;
      // The ray in the view, in double; the table bin from the block pass (its direction known
      // to 1e-4 rad, well within the tables' one-bin margins).
      const PolarTable& table = tables[v];
      const Eigen::Vector3d& hc = table.hc;
      const double qx = hu[v][0] * hc.z() - hc.x() * hu[v][2];
      const double qy = hu[v][1] * hc.z() - hc.y() * hu[v][2];
      RayView& ray = rays[v];
      ray.qn2 = qx * qx + qy * qy;
      ray.a = hc.z() * hc.z();
      ray.b = hc.z() * hu[v][2];
      const int bin = blk.bins[static_cast<std::size_t>(v) * kBlock + j];
      if (bin < 0) {
        ray.rmin2 = 0.0;
        ray.rmax2 = 0.0;
        ray.rect2 = -1.0;
        return;
      }
      ray.rmin2 = table.r2[2 * bin];
      ray.rmax2 = table.r2[2 * bin + 1];
      ray.rect2 = table.r_rect2;
    };
    const std::uint64_t active_views = blk.active[j];
    // Views certified inside below t_hi: inside their image, so the point is seen.
    const bool seen_by_certified = active_views != all_views;
    Eigen::Vector3d h0[64];
    double phi[64];
    ViewTest result[64];
    bool certified_inside[64];
    double t_cur = blk.t_hi[j];
    double t_out = blk.decider[j] >= 0 ? t_cur : blk.t0[j] * (blk.t0[j] < t[i] ? 1.0 + 1e-12 : 1.0);
    int b = blk.decider[j] >= 0 && (active_views >> blk.decider[j] & 1) ? blk.decider[j] : hint_view;
    if (!(active_views >> b & 1)) b = active_views ? __builtin_ctzll(active_views) : 0;
    // Probe step where nothing is certified: 2 tolerances, but at least 1 pixel (the bisection
    // below reaches any finer tolerance in log steps instead of linear ones).
    // (Never below 1e-12 of the radius: a step under the spacing of doubles would not move t.)
    const double min_step = std::max(std::max(2.0 * options.tolerance_px, 1.0) / (1.3 * speed_hint), 1e-12 * radius);
    auto eval = [&](int v) {
      const Eigen::Vector3d& hc = tables[v].hc;
      h0[v] = Eigen::Vector3d(hc.x() + t_cur * hu[v][0], hc.y() + t_cur * hu[v][1], hc.z() + t_cur * hu[v][2]);
      ++summary.projections_tested;
      result[v] = hull->Classify(hull->views[v], h0[v], &phi[v]);
      return !hull->CountsAsInside(result[v]);
    };
    auto safe_step = [&](int v) {
      if (result[v] != ViewTest::kOutside) return 0.0;
      const Eigen::Vector3d h1(-hu[v][0], -hu[v][1], -hu[v][2]);
      return HullAccess::Impl::SafeStepFromImageDistance(h0[v], h1, hull->SafeImageDistance(hull->views[v], phi[v]));
    };
    if (active_views == 0) {  // every view certifies inside up to t_hi (the support plane)
      if (!(t_cur > 0.0)) return Lose(i);
      return Fix(i, t_cur);
    }
    if (blk.decider[j] == b) {
      // t_hi is where the decider's table stops proving "outside". Where its band (rmin, rmax)
      // is narrow the boundary is right below, where the distance field gives no safe step:
      // the first probe step is taken without testing t_hi itself.
      setup(b);
      const RayView& ray = rays[b];
      const double rmin = std::sqrt(ray.rmin2);
      if (ray.rmax2 <= (rmin + kNarrowBandPx) * (rmin + kNarrowBandPx)) t_cur -= min_step;
    }
    for (;;) {
      setup(b);
      if (rays[b].Outside(t_cur)) {  // certified outside down to OutsideFrom
        t_cur = rays[b].OutsideFrom();
        t_out = t_cur;
      }
      if (!(t_cur > 0.0)) {
        hint_view = b;
        return Lose(i);
      }
      certified_inside[b] = false;
      if (eval(b)) {  // outside b: its safe step, at least min_step
        t_out = t_cur;
        t_cur -= std::max(safe_step(b), min_step);
        continue;
      }
      bool seen = seen_by_certified || result[b] == ViewTest::kInside;
      int rejecter = -1;
      bool table_rejected = false;
      // The other active views in the order b + 1, ..., nv - 1, 0, ..., b - 1.
      const std::uint64_t others = active_views & ~(std::uint64_t{1} << b);
      std::uint64_t high = others & (~std::uint64_t{0} << b);
      std::uint64_t low = others & ((std::uint64_t{1} << b) - 1);
      while (high | low) {
        std::uint64_t& bits = high ? high : low;
        const int v = __builtin_ctzll(bits);
        bits &= bits - 1;
        setup(v);
        certified_inside[v] = rays[v].Inside(t_cur);
        if (certified_inside[v]) {
          seen = true;
          continue;
        }
        if (rays[v].Outside(t_cur)) {
          rejecter = v;
          table_rejected = true;
          break;
        }
        if (eval(v)) {
          rejecter = v;
          break;
        }
        seen = seen || result[v] == ViewTest::kInside;
      }
      if (rejecter >= 0) {
        b = rejecter;
        if (!table_rejected) {
          t_out = t_cur;
          t_cur -= std::max(safe_step(b), min_step);
        }
        continue;  // a table rejection jumps at the top of the loop
      }
      if (!seen && ignore_unseen) {  // no view sees the point inside its image: outside
        t_out = t_cur;
        t_cur -= min_step;
        continue;
      }
      break;  // inside every silhouette
    }
    hint_view = b;
    // Bracket [t_in, t_out]: views certified inside over the whole bracket (inactive views,
    // polar table, or inside budget from the distance field moving outward) need no further
    // test.
    double t_in = t_cur;
    if (!(t_out > t_in)) return Fix(i, t_in);
    double speed_max = blk.speed2[j] * (1.0 + 1e-5);  // every view at t_hi (squared; float rounding)
    // The speeds at t_hi stand in for those at t_in when the two are a few pixels apart;
    // otherwise (no table certified the outer part, or the walk went far) every view's own.
    std::uint64_t speed_views = active_views;
    if (blk.decider[j] < 0 || (blk.t_hi[j] - t_in) * std::sqrt(speed_max) > 8.0) {
      speed_max = 0.0;
      speed_views = all_views;
    }
    for (std::uint64_t bits = speed_views & ~active_views; bits != 0; bits &= bits - 1) {
      const int v = __builtin_ctzll(bits);
      setup(v);
      if (tables[v].hc.z() + t_in * hu[v][2] > 1e-12 * std::abs(tables[v].hc.z()))
        speed_max = std::max(speed_max, rays[v].Speed2(t_in));
    }
    for (std::uint64_t bits = active_views; bits != 0; bits &= bits - 1) {
      const int v = __builtin_ctzll(bits);
      if (tables[v].hc.z() + t_in * hu[v][2] > 1e-12 * std::abs(tables[v].hc.z()))
        speed_max = std::max(speed_max, rays[v].Speed2(t_in));
    }
    speed_max = std::sqrt(speed_max);  // the loops took squares
    if (speed_max > 0.0) speed_hint = speed_max;
    const double width_limit = 2.0 * options.tolerance_px / (1.02 * std::max(speed_max, 1e-300));
    if (t_out - t_in <= width_limit) return Fix(i, 0.5 * (t_in + t_out));  // (most rays)
    std::uint64_t check = 0;
    bool skipped_inside = seen_by_certified;
    for (std::uint64_t bits = active_views; bits != 0; bits &= bits - 1) {
      const int v = __builtin_ctzll(bits);
      if (certified_inside[v]) {
        if (rays[v].Inside(t_out)) {
          skipped_inside = true;
          continue;
        }
      } else if (result[v] == ViewTest::kInside) {
        const HullView& view = hull->views[v];
        const double d = hull->subpixel ? (-phi[v] - view.margin_in) * 0.70710678118654752 * (16.0 / 17.0) * (1.0 - 1e-9)
                                        : -phi[v] - 0.9143 - 1.0 / 16.0;
        const Eigen::Vector3d h1(hu[v][0], hu[v][1], hu[v][2]);
        if (d > 0.0 && HullAccess::Impl::SafeStepFromImageDistance(h0[v], h1, d) >= t_out - t_in) {
          skipped_inside = true;
          continue;
        }
      }
      check |= std::uint64_t{1} << v;
    }
    Bisect(i, t_in, t_out, b, check, skipped_inside, hu, rays, h0, phi, result, width_limit);
  }

  // Bisects [t_in, t_out] (inside / outside) testing the views in `check` until it is at most
  // width_limit long (2 tolerances in every view), then fixes ray i at the midpoint.
  void Bisect(std::size_t i, double t_in, double t_out, int b, std::uint64_t check, bool skipped_inside,
              const double (*hu)[3], const RayView* rays, Eigen::Vector3d* h0, double* phi, ViewTest* result,
              double width_limit) {
    const int nv = num_views;
    while (t_out - t_in > width_limit) {
      const double t_cur = 0.5 * (t_in + t_out);
      if (!(t_cur > t_in && t_cur < t_out)) break;  // the bracket is down to adjacent doubles
      bool inside = true;
      bool seen = skipped_inside;
      for (int k = 0; k < nv && inside; ++k) {
        const int v = b + k < nv ? b + k : b + k - nv;
        if (!(check >> v & 1)) continue;
        if (rays[v].Inside(t_cur)) {
          seen = true;
          continue;
        }
        bool outside = rays[v].Outside(t_cur);
        if (!outside) {
          const Eigen::Vector3d& hc = tables[v].hc;
          h0[v] = Eigen::Vector3d(hc.x() + t_cur * hu[v][0], hc.y() + t_cur * hu[v][1], hc.z() + t_cur * hu[v][2]);
          ++summary.projections_tested;
          result[v] = hull->Classify(hull->views[v], h0[v], &phi[v]);
          outside = !hull->CountsAsInside(result[v]);
        }
        if (outside) {
          inside = false;
          b = v;
          break;
        }
        seen = seen || result[v] == ViewTest::kInside;
      }
      if (inside && (seen || !ignore_unseen)) t_in = t_cur;
      else t_out = t_cur;
    }
    Fix(i, 0.5 * (t_in + t_out));
  }
};

SphereCompression::SphereCompression(std::shared_ptr<const VisualHullTest> hull, const Eigen::Vector3d& center,
                                     double radius, const SphereCompressionOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Stopwatch watch;
  std::string why;
  Require(options.Check(&why), "sphere compression options: ", why);
  Require(hull != nullptr, "sphere compression: no visual hull test");
  Require(center.allFinite(), "sphere compression: centre is not finite");
  Require(radius > 0.0 && std::isfinite(radius), "sphere compression: radius must be positive and finite");
  Require(hull->NumViews() <= 64, "sphere compression: at most 64 views are supported");
  Require(hull->AboveSupportPlane(center), "sphere compression: the centre is below the support plane");
  Require(hull->WithinBounds(center), "sphere compression: the centre is outside the hull's bounding ball");
  Impl& m = *impl_;
  m.hull_owner = std::move(hull);
  m.hull = &HullAccess::Get(*m.hull_owner);
  m.options = options;
  m.center = center;
  m.radius = radius;
  m.num_views = static_cast<int>(m.hull->views.size());
  const int n = options.grid_resolution > 0 ? options.grid_resolution : CubeSphereResolutionForCount(options.ns);
  m.topology = MakeSharedCubeSphereTopology(n);
  const std::size_t count = m.topology->size();
  m.positions.resize(count);
  for (std::size_t i = 0; i < count; ++i) m.positions[i] = center + radius * m.topology->directions[i];
  m.states.assign(count, PointState::kMoving);
  m.t.assign(count, radius);
  if (options.mode == CompressionMode::kPaper) {
    m.fine.assign(count, 0.0);
    m.rejecter.assign(count, 0);
  }
  m.active = count;
  // Floor of the paper's coarse step: the tolerance at the centre's scale (largest f / depth).
  double pixels_per_metre = 0.0;
  for (const HullView& view : m.hull->views) {
    const double depth = view.camera.Depth(center);
    if (depth > 0) pixels_per_metre = std::max(pixels_per_metre, std::max(view.camera.intrinsics.fx, view.camera.intrinsics.fy) / depth);
  }
  m.ignore_unseen = m.hull->options.outside_image == OutsideImagePolicy::kIgnoreView;
  if (options.mode == CompressionMode::kFast) {
    m.tables.resize(m.num_views);
    for (const HullView& view : m.hull->views)
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) m.view_rows.push_back(view.M(r, c));
    for (int v = 0; v < m.num_views; ++v) BuildPolarTable(m.hull->views[v], m.hull->subpixel, center, &m.tables[v]);
    m.all_views = m.num_views == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << m.num_views) - 1;
    m.coefficients.resize(m.num_views);
    for (int v = 0; v < m.num_views; ++v) {
      const Eigen::Matrix3d& M = m.hull->views[v].M;
      const Eigen::Vector3d& hc = m.tables[v].hc;
      Impl::ViewCoefficients& c = m.coefficients[v];
      double ax1 = 0, ay1 = 0, bz1 = 0;  // 1-norms
      for (int k = 0; k < 3; ++k) {
        const double ax = hc.z() * M(0, k) - hc.x() * M(2, k);
        const double ay = hc.z() * M(1, k) - hc.y() * M(2, k);
        const double bz = hc.z() * M(2, k);
        c.ax[k] = static_cast<float>(ax);
        c.ay[k] = static_cast<float>(ay);
        c.bz[k] = static_cast<float>(bz);
        ax1 += std::abs(ax);
        ay1 += std::abs(ay);
        bz1 += std::abs(bz);
      }
      c.a = static_cast<float>(hc.z() * hc.z());
      c.inv_a = static_cast<float>(1.0 / (hc.z() * hc.z()));
      // Rounding of a float dot product with a unit vector given in float: the coefficients and
      // u (2^-24 each) and three products and two sums, generously 8 * 2^-24 of the 1-norm; the
      // norm of q (two components, a square root) adds less than doubling it.
      constexpr double kUnit = 8.0 / 16777216.0;
      c.q_error = static_cast<float>(2.0 * kUnit * (ax1 + ay1));
      c.b_error = static_cast<float>(kUnit * bz1);
      // Direction error ~ q_error / |q|: below 1e-4 rad.
      c.q_min = static_cast<float>(1e4 * c.q_error);
      c.valid = m.tables[v].valid;
    }
    // First ray's minimum step: the largest image speed at the sphere's nearest approach to a camera.
    double speed = 0.0;
    for (const HullView& view : m.hull->views) {
      const double depth = view.camera.Depth(center) - radius;
      const double f = std::max(view.camera.intrinsics.fx, view.camera.intrinsics.fy);
      speed = std::max(speed, depth > 1e-9 ? f / depth : f / (1e-3 * radius));
    }
    m.speed_hint = speed > 0 ? speed : 1.0 / radius;
  }
  m.paper_min_step = pixels_per_metre > 0 ? options.tolerance_px / pixels_per_metre : radius * 1e-4;
  m.summary.mode = options.mode;
  m.summary.points_total = count;
  m.summary.points_moving = count;
  m.summary.time_ms = watch.ElapsedMs();
}

SphereCompression::~SphereCompression() = default;

bool SphereCompression::Step() {
  Impl& m = *impl_;
  if (m.summary.Finished()) return false;
  Stopwatch watch;
  if (m.active > 0) {
    const std::size_t count = m.states.size();
    if (m.options.mode == CompressionMode::kPaper) {
      for (std::size_t i = 0; i < count; ++i)
        if (m.states[i] == PointState::kMoving || m.states[i] == PointState::kEntered) m.PaperMove(i);
    } else {
      // Rays in grid order (neighbours share their rejecting view), rays_per_step per
      // iteration (0: all).
      const std::size_t chunk = m.options.rays_per_step > 0 ? static_cast<std::size_t>(m.options.rays_per_step) : count;
      const std::size_t end = std::min(count, m.next_ray + chunk);
      for (std::size_t begin = m.next_ray; begin < end; begin += Impl::kBlock) {
        const std::size_t block_end = std::min(end, begin + Impl::kBlock);
        m.PrepareBlock(begin, block_end);
        for (std::size_t i = begin; i < block_end; ++i)
          if (m.states[i] == PointState::kMoving) m.SolveRay(i, static_cast<int>(i - begin));
      }
      m.next_ray = end;
    }
    ++m.iteration;
  }
  m.summary.iterations = m.iteration;
  m.summary.points_moving = m.active;
  if (m.active == 0) {
    m.summary.termination = CompressionTermination::kAllFixedOrLost;
  } else if (m.iteration >= m.options.max_iterations) {
    m.summary.termination = CompressionTermination::kMaxIterations;
  }
  m.summary.time_ms += watch.ElapsedMs();
  if (m.summary.Finished()) {
    std::ostringstream os;
    os << ToString(m.summary.termination) << " after " << m.iteration << " iterations: " << m.summary.points_fixed
       << " fixed, " << m.summary.points_lost << " lost, " << m.summary.points_moving << " still moving";
    m.summary.message = os.str();
    return false;
  }
  return true;
}

bool SphereCompression::Done() const { return impl_->summary.Finished(); }

std::shared_ptr<const SurfaceSnapshot> SphereCompression::Snapshot() const {
  const Impl& m = *impl_;
  auto s = std::make_shared<SurfaceSnapshot>();
  s->iteration = m.iteration;
  s->final = m.summary.Finished();
  s->center = m.center;
  s->topology = m.topology;
  s->positions = m.positions;
  s->states = m.states;
  if (m.options.compute_normals) {
    const std::size_t count = m.positions.size();
    s->normals.resize(count);
    std::vector<bool> usable(count);
    for (std::size_t i = 0; i < count; ++i) usable[i] = m.states[i] == PointState::kFixed;
    for (std::size_t i = 0; i < count; ++i) {
      const Eigen::Vector3d& radial = m.topology->directions[i];
      s->normals[i] = usable[i] ? GridNormal(*m.topology, m.positions, static_cast<int>(i), usable, radial) : radial;
    }
  }
  return s;
}

SphereCompressionSummary SphereCompression::Run(
    const std::function<void(std::shared_ptr<const SurfaceSnapshot>)>& on_snapshot) {
  if (on_snapshot && impl_->iteration == 0) on_snapshot(Snapshot());
  while (Step()) {
    if (on_snapshot) on_snapshot(Snapshot());
  }
  if (on_snapshot) on_snapshot(Snapshot());
  return impl_->summary;
}

const SphereCompressionSummary& SphereCompression::Summary() const { return impl_->summary; }
std::shared_ptr<const SurfaceTopology> SphereCompression::Topology() const { return impl_->topology; }
const Eigen::Vector3d& SphereCompression::Center() const { return impl_->center; }
double SphereCompression::Radius() const { return impl_->radius; }
int SphereCompression::Iteration() const { return impl_->iteration; }
const std::vector<Eigen::Vector3d>& SphereCompression::Positions() const { return impl_->positions; }
const std::vector<PointState>& SphereCompression::States() const { return impl_->states; }
const std::vector<double>& SphereCompression::Distances() const { return impl_->t; }

std::shared_ptr<const SurfaceSnapshot> CompressSphere(std::shared_ptr<const VisualHullTest> hull,
                                                      const Eigen::Vector3d& center, double radius,
                                                      const SphereCompressionOptions& options,
                                                      SphereCompressionSummary* summary) {
  SphereCompression compression(std::move(hull), center, radius, options);
  compression.Run();
  if (summary) *summary = compression.Summary();
  return compression.Snapshot();
}

}  // namespace fvg
