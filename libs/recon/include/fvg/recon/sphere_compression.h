#pragma once
// Reconstruction by sphere compression (stage 5, the paper's Section III).
//
// ns points on a cube-sphere grid of radius rs around the centre c move radially toward c.
// A point is fixed when it has entered the visual hull; a point that reaches c without entering
// is lost (c outside the object). Every Step() is one iteration (kPaper: each moving point
// makes one move; kFast: rays_per_step rays are solved completely). Two modes
// (docs/reconstruction.md):
//  - kPaper: the paper as written. Coarse step = (distance to c) / steps, so large at first and
//    shrinking; at the first entry the point goes back one step and continues with the fine step
//    (tolerance_px pixel-equivalents); at the second entry it is fixed where it is (inside the
//    hull, within tolerance_px of the surface along its ray).
//  - kFast (default): each ray is solved in one go. Per view, polar tables around the image of
//    c (built once per reconstruction from the classification boundary's 1/4-pixel sub-cells)
//    give, per direction, radii below which every point is inside and beyond which every
//    point is outside that view. A vectorised pass over blocks of 128 rays finds, per ray, the
//    lowest distance t_hi above which one view proves the whole ray outside, and the views
//    that prove it inside up to t_hi (most of them: they are never looked at again). From
//    t_hi down only the others are tested: table jumps, safe steps from the view's signed
//    distance field, and where nothing is certified probe steps of max(1, 2 * tolerance_px) / 1.3
//    pixel-equivalents. The step that enters brackets the crossing between the last outside
//    and the first inside position; views proven inside over the whole bracket are dropped,
//    the bracket is bisected with the others until it projects to at most 2 * tolerance_px
//    pixels in every view, and the point is fixed at its midpoint (within tolerance_px of the
//    surface along its ray). Rays are solved rays_per_step per iteration.
// Both reach the first crossing of the ray (from outside) with the hull boundary, to
// tolerance_px; hull parts thinner than a step along a ray can be stepped over (paper: its
// coarse step; fast: its probe step, about a pixel). A support plane (VisualHullTestOptions::
// support_plane) bounds the hull too: rays start where they come up through it.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "fvg/core/surface.h"
#include "fvg/recon/visual_hull_test.h"

namespace fvg {

enum class CompressionMode { kPaper, kFast };
// "sphere-paper"/"paper" -> kPaper, "sphere"/"fast" -> kFast; throws fvg::Error otherwise.
CompressionMode ParseCompressionMode(const std::string& text);
std::string ToString(CompressionMode mode);  // "sphere-paper" | "sphere"

// Range of SphereCompressionOptions::tolerance_px.
inline constexpr double kMinTolerancePx = 1e-4;
inline constexpr double kMaxTolerancePx = 1e6;

struct SphereCompressionOptions {
  CompressionMode mode = CompressionMode::kFast;
  int ns = 6000;               // requested point count; grid N = CubeSphereResolutionForCount(ns)
  int grid_resolution = 0;     // > 0 overrides ns: N points per cube-face edge
  int steps = 20;              // kPaper: coarse step = distance to the centre / steps
  double tolerance_px = 0.5;   // final accuracy along each ray, in pixel-equivalents
  int max_iterations = 100000; // safety stop (Summary says so)
  bool compute_normals = true; // snapshots carry grid normals (fixed points; others: radial)
  // kFast solves each ray in one go; one Step() (iteration) solves this many rays in grid order
  // (0: all rays in one iteration). Snapshots are published per iteration as in kPaper.
  int rays_per_step = 0;

  bool Check(std::string* why = nullptr) const;
};

enum class CompressionTermination {
  kRunning,             // not finished yet
  kAllFixedOrLost,      // normal end
  kMaxIterations,       // stopped by options.max_iterations
};
std::string ToString(CompressionTermination termination);

struct SphereCompressionSummary {
  CompressionMode mode = CompressionMode::kFast;
  int iterations = 0;
  std::size_t points_total = 0;
  std::size_t points_fixed = 0;
  std::size_t points_lost = 0;
  std::size_t points_moving = 0;       // still moving (incl. entered once) when it stopped
  std::uint64_t projections_tested = 0;  // point-in-view projections
  std::uint64_t table_lookups = 0;       // kFast: polar-table bins read (one per view and ray)
  double time_ms = 0.0;                  // total in Step() calls (and the constructor)
  CompressionTermination termination = CompressionTermination::kRunning;
  std::string message;                   // why it stopped, human readable

  bool Finished() const { return termination != CompressionTermination::kRunning; }
};

// Not thread-safe by itself: call Step() and Snapshot() from one thread (the reconstruction
// thread) and hand the snapshots to others (e.g. through fvg::SnapshotChannel); snapshots are
// immutable and safe to read anywhere. The VisualHullTest may be shared by several instances.
class SphereCompression {
 public:
  // `hull` is shared (kept alive by the pointer). `radius` is the verified bounding-sphere radius.
  // Throws fvg::Error on invalid options, a non-positive radius or a non-finite centre.
  SphereCompression(std::shared_ptr<const VisualHullTest> hull, const Eigen::Vector3d& center,
                    double radius, const SphereCompressionOptions& options = {});
  ~SphereCompression();
  SphereCompression(const SphereCompression&) = delete;
  SphereCompression& operator=(const SphereCompression&) = delete;

  // One iteration (kPaper: every moving point moves once; kFast: the next rays_per_step rays
  // are solved). Returns false when nothing is left to do
  // (every point fixed or lost, or max_iterations reached); then the summary is final.
  bool Step();
  bool Done() const;

  // Immutable snapshot of the current state (iteration, positions, states, normals when
  // options.compute_normals); shares the topology. O(ns) copy; call it once per published step.
  std::shared_ptr<const SurfaceSnapshot> Snapshot() const;

  // Steps until done, calling `on_snapshot` with the initial sphere (iteration 0) and after
  // every iteration (the last one has final = true). Returns the summary.
  SphereCompressionSummary Run(
      const std::function<void(std::shared_ptr<const SurfaceSnapshot>)>& on_snapshot = {});

  const SphereCompressionSummary& Summary() const;
  std::shared_ptr<const SurfaceTopology> Topology() const;
  const Eigen::Vector3d& Center() const;
  double Radius() const;
  int Iteration() const;
  // Current state without copying (valid until the next Step()).
  const std::vector<Eigen::Vector3d>& Positions() const;
  const std::vector<PointState>& States() const;
  // Distance from the centre along each point's direction.
  const std::vector<double>& Distances() const;

 private:
  friend struct CompressionAccess;  // internal: the fast mode's polar tables (src/compression_rays.h)
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Convenience: runs to the end and returns the final snapshot (normals per options).
std::shared_ptr<const SurfaceSnapshot> CompressSphere(std::shared_ptr<const VisualHullTest> hull,
                                                      const Eigen::Vector3d& center, double radius,
                                                      const SphereCompressionOptions& options,
                                                      SphereCompressionSummary* summary = nullptr);

}  // namespace fvg
