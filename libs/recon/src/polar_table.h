#pragma once
// Internal: the fast mode's polar tables (fast_compression.cpp), one per view.
#include <Eigen/Core>
#include <vector>

#include "hull_internal.h"

namespace fvg {

// Builds of the vectorised loops (here and in fast_compression.cpp) for newer CPUs, picked at
// load time (glibc ifunc); none under the sanitizers, whose run-time starts after ifunc
// resolution.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__SANITIZE_THREAD__) && \
    !defined(__SANITIZE_ADDRESS__)
#define FVG_CLONES_V4_V3 __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#define FVG_CLONES_V3 __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define FVG_CLONES_V4_V3
#define FVG_CLONES_V3
#endif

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
constexpr int kPolarBins = 1024;  // a power of two (cyclic indices by masking)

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

// Builds `table` for `view` around the centre (table->valid false: no certificate from this
// view). Defined with FVG_CLONES_V3; the declaration carries no clones attribute, so that callers
// in other files call the one load-time resolved symbol.
void BuildPolarTable(const HullView& view, bool subpixel, const Eigen::Vector3d& center, PolarTable* table);

}  // namespace fvg
