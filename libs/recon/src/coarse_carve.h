#pragma once
// Internal: a coarse voxel carve of the visual hull inside a box, shared by the centre search
// (deepest point), the coverage centres of non-star-shaped hulls and the silhouette
// consistency check.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <vector>

#include "fvg/recon/visual_hull_test.h"

namespace fvg {
struct PolarTable;
}

namespace fvg::recon_detail {

struct VoxelBox {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // centre of voxel (0, 0, 0)
  double step = 0.0;                                 // voxel edge (m)
  int nx = 0, ny = 0, nz = 0;
  std::size_t size() const { return static_cast<std::size_t>(nx) * ny * nz; }
  std::size_t Index(int x, int y, int z) const {
    return (static_cast<std::size_t>(z) * ny + y) * nx + x;
  }
  Eigen::Vector3d Center(int x, int y, int z) const { return origin + step * Eigen::Vector3d(x, y, z); }
  Eigen::Vector3d Center(std::size_t index) const {
    const int x = static_cast<int>(index % nx);
    const int y = static_cast<int>((index / nx) % ny);
    const int z = static_cast<int>(index / (static_cast<std::size_t>(nx) * ny));
    return Center(x, y, z);
  }
};

// Cubic voxels covering [lo, hi], `resolution` voxels along the longest side.
VoxelBox MakeVoxelBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int resolution);

struct CoarseCarve {
  VoxelBox box;
  // Inside distance at each voxel centre (InsideDepth), metres; negative outside.
  std::vector<float> depth_m;
  // Conservative exclusion (with_exclusions): a view excludes a voxel when the voxel's bounding
  // sphere projects wholly outside its silhouette, so every voxel that meets the hull keeps
  // excluded_by == 0. first_excluder: the lowest excluding view (valid when excluded_by > 0).
  std::vector<std::uint8_t> excluded_by;  // capped at 255
  std::vector<std::uint16_t> first_excluder;
  std::vector<std::uint8_t> seen_by;      // views whose image holds the voxel centre (capped)
  bool Inside(std::size_t i) const { return depth_m[i] > 0.0f; }
};

// inside_only (without exclusions): depth_m exact where it is > 0 (the voxel is inside); outside
// voxels stop at the first view or bound that carves them, so their depth_m is only some
// value <= 0.
CoarseCarve CarveCoarse(const VisualHullTest& hull, const VoxelBox& box, bool with_exclusions,
                        bool inside_only = false);

// Inside distance of a point: the smallest over the views that see it of (distance of its
// projection to the silhouette outline) x depth / focal length, i.e. the radius (m) of a ball
// around the point that projects inside every silhouette to first order; also bounded by the
// support plane. Negative outside (the largest violation), -inf where the hull test says no
// view sees it.
double InsideDepth(const VisualHullTest& hull, const Eigen::Vector3d& point);
// InsideDepth where it exceeds `threshold`; otherwise some value <= threshold (the views stop at
// the first that brings the minimum down to it, `first_view` first, then set to that view).
double InsideDepthAbove(const VisualHullTest& hull, const Eigen::Vector3d& point, double threshold,
                        int* first_view = nullptr);

// Pattern search (axes and diagonals, halving steps) for a local maximum of InsideDepth from
// `start`, never moving farther than `max_travel` from it. Returns the point and its depth.
Eigen::Vector3d ClimbInsideDepth(const VisualHullTest& hull, const Eigen::Vector3d& start, double initial_step,
                                 double min_step, double max_travel, double* depth);

// Star certificates around a target point (the end of the segments InsideRun marches): per view,
// from the polar table of its silhouette around the target's image (polar_table.h), the radius
// per direction bin within which every image point is one the view classifies inside. A point x
// whose image lies within that radius in the bins around its direction (or within the radius of
// every bin) is *certified* by the view: the image of the segment from x to the target runs
// straight from x's image to the target's, so every point of the segment passes the view's test.
// When every view certifies x, and x and the target are inside the support plane and the
// bounding ball (both convex), every point of the segment from x to the target is inside the
// hull.
struct StarCertificate {
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  bool within_bounds = false;  // the target inside the plane and the ball, with a margin
  struct View {
    bool valid = false;  // the target's image inside the silhouette and the table's rectangle
    double cx = 0.0, cy = 0.0;  // the target's image
    double disc2 = 0.0;         // squared radius certified in every direction (rounded down)
    std::vector<float> bin_r2;  // per bin: squared radius certified there and in both neighbour
                                // bins (rounded down), so that rounding of a direction is covered
  };
  std::vector<View> views;
  bool every_view_valid = false;
  std::size_t ValidViews() const;
};
// `tables`: the views' polar tables around `target` when the caller has them (a fast-mode
// compression around it: CompressionAccess::PolarTables); else they are built, views in parallel.
StarCertificate MakeStarCertificate(const VisualHullTest& hull, const Eigen::Vector3d& target,
                                    const std::vector<PolarTable>* tables = nullptr);
// Whether every view certifies the segment from `from` to the certificate's target (then every
// point of it is inside the hull).
bool SegmentCertified(const VisualHullTest& hull, const StarCertificate& certificate, const Eigen::Vector3d& from);

// How far the straight segment from `from` toward `to` stays inside the hull: an inside march
// with steps certified by every view's distance field, and probe steps of `probe_px`
// pixel-equivalents where nothing is certified. Returns the distance from `from` of the first
// probe found outside (0 when `from` is outside), or +inf when the whole segment is inside.
// Gaps thinner than a probe step can be stepped over.
// `certificate` (around `to`; ignored for another target): the march ends, with +inf, at the
// first of its points that every view certifies (StarCertificate), because every probe it would
// still take lies on the certified rest of the segment. The result is the same as without it.
// `from_is_inside`: the caller has just found hull.Contains(from) true (not tested again).
double InsideRun(const VisualHullTest& hull, const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                 double probe_px = 1.0, std::uint64_t* projections = nullptr,
                 const StarCertificate* certificate = nullptr, bool from_is_inside = false);
inline bool SegmentInsideHull(const VisualHullTest& hull, const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                              double probe_px = 1.0, std::uint64_t* projections = nullptr,
                              const StarCertificate* certificate = nullptr) {
  return InsideRun(hull, from, to, probe_px, projections, certificate) == std::numeric_limits<double>::infinity();
}

// SegmentInsideHull view by view: a segment in front of a camera projects to a straight image
// segment, and the segment is inside the hull when both ends are within the bounds (convex) and
// its image is inside every silhouette. Each view marches its own image segment: steps its own
// field certifies inside, and where it certifies less than `probe_px` pixels, the next
// `probe_px` pixels tested exactly (every point of them, cell by cell of the bilinear fields),
// so a view far from its outline takes a few long steps (the 3D march steps every view by the
// shortest step of any), and no outside stretch is stepped over, however thin (the 3D march
// probes points). With kSubpixel classes only (kPixel: InsideRun). Under kIgnoreView a view
// marches the stretch of its image segment that lies in its image (it does not veto points
// outside it), as long as some view sees both ends (so that some view sees every point). Other
// segments that leave an image, and those that reach behind a camera, are marched by InsideRun.
// The views are tried from *first_view on (when given; set to the view that rejects the
// segment): the answer does not depend on the order, the work does. `projections` counts the
// field reads (points and cells). `certificate` (around `to`; ignored for another target): each
// view leaves out the part of its image segment that it certifies (StarCertificate); the answer
// is the same as without it.
bool SegmentInsideHullByViews(const VisualHullTest& hull, const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                              double probe_px = 1.0, std::uint64_t* projections = nullptr, int* first_view = nullptr,
                              const StarCertificate* certificate = nullptr);

}  // namespace fvg::recon_detail
