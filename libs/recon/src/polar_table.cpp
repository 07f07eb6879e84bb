#include "polar_table.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace fvg {
namespace {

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

}  // namespace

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
  // The extents an item (a disk of radius item_pad at distance rho) gives: outer rounded up, inner down.
  auto outer_extent = [](double rho, double item_pad) {
    return static_cast<float>((rho + item_pad) * (1.0 + 1e-6) + 1e-3);
  };
  auto inner_extent = [](double rho, double item_pad) {
    return static_cast<float>(std::max(0.0, (rho - item_pad) * (1.0 - 1e-6) - 1e-3));
  };
  auto fill_outer = [&](double dx, double dy, double item_pad) {
    const double rho = std::sqrt(dx * dx + dy * dy);
    const float value = outer_extent(rho, item_pad);
    auto fill = [&](int k) { r[2 * k + 1] = std::max(r[2 * k + 1], value); };
    if (!ForDiskBins(dx, dy, rho, item_pad, fill))
      for (int k = 0; k < kPolarBins; ++k) fill(k);
  };
  auto fill_inner = [&](double dx, double dy, double item_pad) {
    const double rho = std::sqrt(dx * dx + dy * dy);
    const float value = inner_extent(rho, item_pad);
    inner = ForDiskBins(dx, dy, rho, item_pad, [&](int k) { r[2 * k] = std::min(r[2 * k], value); }) && inner;
  };
  // fill_outer and fill_inner of one item in one pass over its bins.
  auto fill_both = [&](double dx, double dy, double item_pad) {
    const double rho = std::sqrt(dx * dx + dy * dy);
    const float outer = outer_extent(rho, item_pad);
    const float inner_value = inner_extent(rho, item_pad);
    const bool outside_disk = ForDiskBins(dx, dy, rho, item_pad, [&](int k) {
      r[2 * k] = std::min(r[2 * k], inner_value);
      r[2 * k + 1] = std::max(r[2 * k + 1], outer);
    });
    if (!outside_disk) {
      for (int k = 0; k < kPolarBins; ++k) r[2 * k + 1] = std::max(r[2 * k + 1], outer);
      inner = false;
    }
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
    // read-modify-writes through memory would be most of the set-up's time).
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
        fill_both(xs[j] - table->cx, ys[j] - table->cy, kPad);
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

}  // namespace fvg
