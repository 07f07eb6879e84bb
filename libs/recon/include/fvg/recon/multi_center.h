#pragma once
// Sphere compression from several centres, for visual hulls that are not star-shaped around one
// centre (stage 3: rays that miss the hull from one centre are covered from others;
// docs/reconstruction.md, "Several centres").
//
// The main centre's grid is compressed first (SphereCompression). Its fixed points are then
// classified: a point is *seen* from the centre when the segment from it (just inside the
// surface) to the centre stays inside the hull; otherwise the ray crossed another part of the
// hull first and left it again on its way to the centre (*hidden*), or it never entered (*lost*).
// Seen points form a surface star-shaped around its centre, on which the grid's rings are true
// neighbourhoods; hidden points are not. While hidden points are left that no centre's surface
// represents, a further centre is placed where it sees most of them (candidates: the deepest point
// of each hidden point's inside chord toward the main centre; score: how many of a sample of the
// hidden points it sees), and its own cube-sphere grid, of the same resolution and around a
// sphere holding the main one, is compressed and classified the same way. A further centre's
// point belongs to the merged surface when it is seen from its centre and no earlier centre
// samples the surface there (one of its surface points lies on a ray within a grid spacing of the
// point's direction, at the point's distance to within `cover_reach` grid spacings).
//
// The merged surface (snapshots): the union of the centres' grids, block b = centre b
// (SurfaceTopology::grid_count, SurfaceSnapshot::centers). Points of the merged surface are
// kFixed; hidden, duplicate and lost points are kLost at their centre. Normals come from each
// block's own rings. The final snapshot's topology also links each fixed point across the seams:
// a ring entry that is not on the surface is replaced by the nearest surface point of another
// block (StitchCubeSphereBlocks), so the planner's 8-neighbour moves cross from one centre's part
// to the next. With one centre and no hidden point the result equals SphereCompression's.
#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "fvg/core/json.h"
#include "fvg/core/surface.h"
#include "fvg/recon/sphere_compression.h"
#include "fvg/recon/visual_hull_test.h"

namespace fvg {

struct CoverageOptions {
  // false: plain sphere compression from the main centre (no classification, no further centre).
  bool enabled = true;
  int max_centers = 8;                     // the main centre included
  // No further centre once at most this fraction of the main grid's rays is left uncovered.
  double min_uncovered_fraction = 0.002;
  double probe_px = 1.0;      // visibility march: probe step where no view certifies (pixel-equivalents)
  int candidate_count = 32;   // candidate centres examined for each further centre
  int sample_count = 128;     // uncovered points sampled to score them
  double cover_reach = 2.0;   // "represented": depth window along a ray, in grid spacings
  // Visibility marches end where every view's polar table around the centre certifies the rest
  // of the segment (docs/reconstruction.md, "Several centres"); the classification is the same
  // either way (false: every march runs to its end, for comparison).
  bool star_certificates = true;
  bool Check(std::string* why = nullptr) const;
};

struct CenterSummary {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.0;          // of its initial sphere
  double depth_m = 0.0;         // inside distance of the centre (negative: outside the hull)
  std::size_t rays = 0;
  std::size_t surface = 0;      // its points on the merged surface
  std::size_t hidden = 0;       // fixed, but the segment to the centre leaves the hull
  std::size_t lost = 0;         // reached the centre without entering the hull
  std::size_t duplicates = 0;   // seen, but an earlier centre's surface already has them
  std::size_t covered = 0;      // further centres: main-grid hidden points its surface represents
  SphereCompressionSummary compression;
  Json ToJson() const;
};

struct MultiCenterSummary {
  std::vector<CenterSummary> centers;
  std::size_t points_total = 0;    // grid points of every centre
  std::size_t points_fixed = 0;    // on the merged surface
  // The main grid's rays whose part of the hull is on no centre's surface (`points_lost`):
  // `lost_never_entered` reached the main centre without entering the hull (it lies outside the
  // hull there), `lost_hidden` crossed another part of the hull first and no centre sees it.
  std::size_t points_lost = 0;
  std::size_t lost_never_entered = 0;
  std::size_t lost_hidden = 0;
  std::size_t main_rays = 0;
  double lost_fraction = 0.0;      // points_lost / main_rays
  std::size_t points_moving = 0;   // still moving when it stopped (max iterations)
  int iterations = 0;
  std::uint64_t projections_tested = 0;  // compressions + visibility marches
  double time_ms = 0.0;
  double classify_ms = 0.0;        // visibility tests and centre placement
  CompressionTermination termination = CompressionTermination::kRunning;
  std::string message;
  bool Finished() const { return termination != CompressionTermination::kRunning; }
  Json ToJson() const;
};

class MultiCenterCompression {
 public:
  // `main_center` and `radius`: the verified bounding sphere. Throws fvg::Error on invalid options.
  MultiCenterCompression(std::shared_ptr<const VisualHullTest> hull, const Eigen::Vector3d& main_center,
                         double radius, const SphereCompressionOptions& compression = {},
                         const CoverageOptions& coverage = {});
  ~MultiCenterCompression();
  MultiCenterCompression(const MultiCenterCompression&) = delete;
  MultiCenterCompression& operator=(const MultiCenterCompression&) = delete;

  // One iteration: a compression step of the current centre, or the classification of a
  // finished grid (and the placement of the next centre). false when everything is done.
  bool Step();
  bool Done() const;
  // The merged surface now (see the header comment); immutable, O(points) copy.
  std::shared_ptr<const SurfaceSnapshot> Snapshot() const;
  MultiCenterSummary Run(const std::function<void(std::shared_ptr<const SurfaceSnapshot>)>& on_snapshot = {});
  const MultiCenterSummary& Summary() const;
  // The main centre's compression (iterations, projections, time of the main grid alone).
  const SphereCompressionSummary& MainSummary() const;
  int GridResolution() const;

 private:
  bool StepOnce();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Convenience: runs to the end and returns the final merged snapshot.
std::shared_ptr<const SurfaceSnapshot> CompressSphereCovered(std::shared_ptr<const VisualHullTest> hull,
                                                             const Eigen::Vector3d& center, double radius,
                                                             const SphereCompressionOptions& compression,
                                                             const CoverageOptions& coverage,
                                                             MultiCenterSummary* summary = nullptr);

}  // namespace fvg
