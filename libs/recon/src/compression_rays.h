#pragma once
// Internal: what both sphere-compression modes work on (fvg/recon/sphere_compression.h). The
// rays (grid directions from the centre c) with each point's distance along its ray, position
// and state; the views of the hull test; and the counted projection of a point into a view.
// A mode is a CompressionAlgorithm that moves the points: PaperCompression
// (paper_compression.cpp, the paper's coarse and fine steps) or FastCompression
// (fast_compression.cpp, each ray solved in one go with polar tables, polar_table.h).
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "fvg/core/surface.h"
#include "fvg/recon/sphere_compression.h"
#include "hull_internal.h"

namespace fvg {

struct PolarTable;

struct CompressionRays {
  std::shared_ptr<const VisualHullTest> hull_owner;
  const HullAccess::Impl* hull = nullptr;
  SphereCompressionOptions options;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0;
  std::shared_ptr<const SurfaceTopology> topology;  // the rays: topology->directions
  int num_views = 0;
  bool ignore_unseen = false;  // kIgnoreView: a point no view sees inside its image is outside

  // Per point (ray).
  std::vector<Eigen::Vector3d> positions;
  std::vector<PointState> states;
  std::vector<double> t;  // distance from the centre (current position)
  std::size_t active = 0;  // points still moving (kMoving or kEntered)
  SphereCompressionSummary summary;

  Eigen::Vector3d PointAt(std::size_t i, double ti) const { return center + ti * topology->directions[i]; }

  // Homogeneous image point h = M_v x + m_v classified in view v (one counted projection);
  // *phi as HullAccess::Impl::Classify.
  ViewTest Project(int v, const Eigen::Vector3d& h, double* phi) {
    ++summary.projections_tested;
    return hull->Classify(hull->views[v], h, phi);
  }

  // The ray's own entries (SetFixed, SetLost: safe for different rays at once), then the counts.
  void SetFixed(std::size_t i, double ti) {
    t[i] = ti;
    positions[i] = PointAt(i, ti);
    states[i] = PointState::kFixed;
  }
  void SetLost(std::size_t i) {
    t[i] = 0.0;
    positions[i] = center;
    states[i] = PointState::kLost;
  }
  void Fix(std::size_t i, double ti) {
    SetFixed(i, ti);
    --active;
    ++summary.points_fixed;
  }
  void Lose(std::size_t i) {
    SetLost(i);
    --active;
    ++summary.points_lost;
  }
};

// One mode of sphere compression over the shared rays (which it holds by reference and which
// outlive it). Iterate() is one iteration of SphereCompression::Step(), called while points
// are active; the caller keeps the iteration count and the termination.
class CompressionAlgorithm {
 public:
  virtual ~CompressionAlgorithm() = default;
  virtual void Iterate() = 0;
  // Its polar tables around the centre, one per view (kFast); null when it has none.
  virtual const std::vector<PolarTable>* PolarTables() const { return nullptr; }
};

// kPaper: every moving point makes one coarse or fine step per iteration.
std::unique_ptr<CompressionAlgorithm> MakePaperCompression(CompressionRays& rays);
// kFast: options.rays_per_step rays (0: all) solved per iteration; builds the per-view polar
// tables (the set-up SphereCompressionSummary::time_ms counts with the constructor).
std::unique_ptr<CompressionAlgorithm> MakeFastCompression(CompressionRays& rays);

struct CompressionAccess {
  // The polar tables around the compression's centre that its fast mode built (null in the paper
  // mode): the multi-centre classification's star certificate around the same centre reuses them.
  static const std::vector<PolarTable>* PolarTables(const SphereCompression& compression);
};

}  // namespace fvg
