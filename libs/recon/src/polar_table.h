#pragma once
// Internal: polar tables of the silhouettes around the image of a centre, one per view (the fast
// compression's certified bounds along rays from the centre, and the multi-centre
// classification's certificate that a segment to the centre stays inside a view's silhouette).
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "hull_internal.h"

namespace fvg {

// Builds of the vectorised loops (polar_table.cpp, fast_compression.cpp) for newer CPUs, picked
// at load time (glibc ifunc); none under the sanitizers, whose run-time starts after ifunc
// resolution. The CMake option FVG_SIMD_CLONES leaves out the AVX-512 build (v3: what a CPU
// without AVX-512 runs, measurable on one with it) or every clone (none).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__SANITIZE_THREAD__) && \
    !defined(__SANITIZE_ADDRESS__) && !defined(FVG_SIMD_CLONES_NONE)
#if defined(FVG_SIMD_CLONES_NO_V4)
#define FVG_CLONES_V4_V3 __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define FVG_CLONES_V4_V3 __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#endif
#define FVG_CLONES_V3 __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define FVG_CLONES_V4_V3
#define FVG_CLONES_V3
#endif

constexpr int kPolarBins = 1024;  // a power of two (cyclic indices by masking)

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

// Builds `table` for `view` around `center` (table->valid false: no bound from this view).
// (Its definition has FVG_CLONES_V3; on this declaration the attribute would make every caller
// emit a resolver of its own for clones that only polar_table.cpp has.)
void BuildPolarTable(const HullView& view, bool subpixel, const Eigen::Vector3d& center, PolarTable* table);

}  // namespace fvg
