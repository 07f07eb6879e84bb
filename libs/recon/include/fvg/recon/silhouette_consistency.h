#pragma once
// Silhouette consistency across views (docs/reconstruction.md, "Silhouette consistency").
//
// A coarse carve of the bounding box (cubic voxels) records, per voxel, how many views exclude
// it; a view excludes a voxel only when the voxel's bounding ball projects wholly outside its
// silhouette, so every voxel that meets the hull is kept by every view. The hull of the views
// other than i is then the set of voxels that no view but i excludes, counting only those voxels
// that at least half of the other views see inside their images (evidence, not absence of it:
// beyond most frames nothing is kept or carved by the others), attached to the hull of all views;
// its projection into view i (each voxel drawn as the disc of its ball) is P_i. For each view:
//  - covered_fraction = |M_i ∩ P_i| / |M_i|: how much of its mask the other views' hull covers
//    (low: the mask holds something the others carve, e.g. background blobs; harmless for the
//    hull, which is an intersection);
//  - missed_fraction = |P_i \ M_i| / |P_i|: how much of the others' hull projection its mask
//    misses. Part of it is the voxels' own padding (their discs reach beyond the outline);
//    `carved_fraction` counts only what view i alone carves beyond its outer outline: P_i
//    minus the same drawing of the hull of all views, outside the mask with its holes filled
//    (holes are judged across views by ResolveHoles: a hole no other view sees through is
//    filled). A view carves some of it legitimately (the others cannot see every concavity it
//    sees), more where its mask misses object.
// A view is *suspect* when its carved region is at least `suspect_fraction` of P_i and holds a
// disc of `suspect_depth` x the mask's equivalent radius (and of 3 voxel footprints): it carves
// away a thick part of what all the others keep (a missing leg, a shadow taken for background),
// the error that makes fingers close on empty model space; what views legitimately carve alone
// (concavities only they see) comes in thin wedges along the outline. Its repair adds to M_i the
// parts of its carved region that are that deep, widened by the voxel padding and limited to
// P_i \ M_i: the view stops carving the thick part every other view keeps, and keeps carving
// the thin wedges it sees alone.
//
// Holes (ResolveHoles): a hole of view i is real (a mug handle) when another view sees through
// the same place: of the voxels of the hull (masks with every hole filled) that project into the
// hole, at least `hole_confirmation` project into holes of one other view. Holes that no other
// view confirms are filled (a dark patch on the object taken for background).
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "fvg/core/camera.h"
#include "fvg/core/json.h"
#include "fvg/recon/visual_hull_test.h"

namespace fvg {

struct ConsistencyOptions {
  int voxel_resolution = 96;        // voxels along the longest side of the carve's box
  double suspect_fraction = 0.01;   // carved fraction (of P_i) that makes a view suspect ...
  double suspect_depth = 0.1;       // ... when the carved region is also this deep (x the mask's
                                    // equivalent radius; at least 3 voxel footprints)
  double hole_confirmation = 0.5;   // fraction of a hole's voxels another view must see through
  bool Check(std::string* why = nullptr) const;
};

struct ViewConsistency {
  std::string name;
  double mask_px = 0;              // |M_i|
  double others_hull_px = 0;       // |P_i|
  double covered_fraction = 1.0;   // |M_i ∩ P_i| / |M_i|
  double missed_fraction = 0.0;    // |P_i \ M_i| / |P_i|
  double carved_fraction = 0.0;    // the part of it beyond the voxel padding
  int carved_px = 0;
  double carved_depth_px = 0;      // radius of the largest disc inside the carved region
  Eigen::Vector2d carved_centroid = Eigen::Vector2d::Zero();  // where (pixels), when carved_px > 0
  double footprint_px = 0;         // voxel disc radius in this view (median)
  double suspect_depth_px = 0;     // how deep a carved region must be to make it suspect
  bool suspect = false;
  std::string reason;              // for suspects: what it carves
  Json ToJson() const;
};

struct SilhouetteConsistency {
  std::vector<ViewConsistency> views;
  std::vector<std::size_t> suspects;  // view indices
  double voxel_m = 0;
  int nx = 0, ny = 0, nz = 0;
  std::size_t hull_voxels = 0;        // kept by every view
  double median_carved_fraction = 0;
  double time_ms = 0;
  std::string message;
  // P_i per view (CV_8UC1 0/255), and the same drawing of the hull of all views, for repairs.
  std::vector<cv::Mat> others_hull;
  std::vector<cv::Mat> own_hull;
  Json ToJson() const;
};

// `masks` as VisualHullTest takes them; the box is the cube around the sphere (center, radius)
// (the verified bounding sphere). Views are named `names` (may be empty: "view k").
SilhouetteConsistency CheckSilhouetteConsistency(const std::vector<Camera>& cameras, const std::vector<cv::Mat>& masks,
                                                 const std::vector<std::string>& names, const Eigen::Vector3d& center,
                                                 double radius, const VisualHullTestOptions& hull_options = {},
                                                 const ConsistencyOptions& options = {});

// The repaired mask of view `view` (see the header comment); the mask itself when it is not suspect.
cv::Mat RepairedMask(const SilhouetteConsistency& consistency, std::size_t view, const cv::Mat& mask);

struct HoleResolution {
  std::vector<cv::Mat> masks;      // the input masks with unconfirmed holes filled
  std::vector<int> holes_kept;     // per view
  std::vector<int> holes_filled;   // per view
  double time_ms = 0;
  Json ToJson(const std::vector<std::string>& names) const;
};
// Only holes of at least `min_hole_px` pixels are examined (smaller ones are kept as they are),
// and only in views with examine[v] != 0 (all when empty); every view's holes can confirm.
HoleResolution ResolveHoles(const std::vector<Camera>& cameras, const std::vector<cv::Mat>& masks,
                            const Eigen::Vector3d& center, double radius, const VisualHullTestOptions& hull_options = {},
                            const ConsistencyOptions& options = {}, int min_hole_px = 1,
                            const std::vector<std::uint8_t>& examine = {});

}  // namespace fvg
