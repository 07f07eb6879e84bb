// Sphere compression as the paper writes it (CompressionMode::kPaper, fvg/recon/sphere_compression.h):
// every moving point steps toward the centre by (distance to c) / steps; at its first entry into
// the hull it goes back one step and continues with the fine step (tolerance_px
// pixel-equivalents), at the second entry it is fixed.
#include <algorithm>

#include "compression_rays.h"

namespace fvg {
namespace {

class PaperCompression final : public CompressionAlgorithm {
 public:
  explicit PaperCompression(CompressionRays& rays) : rays_(rays) {
    const std::size_t count = rays.t.size();
    fine_.assign(count, 0.0);
    rejecter_.assign(count, 0);
    // Floor of the coarse step: the tolerance at the centre's scale (largest f / depth), so
    // that a point outside the hull reaches c (lost) in a bounded number of steps.
    double pixels_per_metre = 0.0;
    for (const HullView& view : rays.hull->views) {
      const double depth = view.camera.Depth(rays.center);
      if (depth > 0)
        pixels_per_metre = std::max(pixels_per_metre, std::max(view.camera.intrinsics.fx, view.camera.intrinsics.fy) / depth);
    }
    min_step_ = pixels_per_metre > 0 ? rays.options.tolerance_px / pixels_per_metre : rays.radius * 1e-4;
  }

  void Iterate() override {
    const std::size_t count = rays_.states.size();
    for (std::size_t i = 0; i < count; ++i)
      if (rays_.states[i] == PointState::kMoving || rays_.states[i] == PointState::kEntered) Move(i);
  }

 private:
  // Inside every silhouette? Tests the view that rejected the point last first and remembers
  // the new rejecter.
  bool Inside(std::size_t i, const Eigen::Vector3d& p) {
    const HullAccess::Impl& hull = *rays_.hull;
    if (!hull.WithinBounds(p)) return false;  // below the support plane or outside the ball: no view needed
    const int num_views = rays_.num_views;
    const int first = rejecter_[i];
    bool seen = false;
    for (int k = 0; k < num_views; ++k) {
      const int v = (first + k) % num_views;
      const HullView& view = hull.views[v];
      const ViewTest r = rays_.Project(v, view.M * p + view.m, nullptr);
      if (!hull.CountsAsInside(r)) {
        rejecter_[i] = v;
        return false;
      }
      seen = seen || r == ViewTest::kInside;
    }
    return seen || !rays_.ignore_unseen;
  }

  void Move(std::size_t i) {
    std::vector<double>& t = rays_.t;
    if (rays_.states[i] == PointState::kMoving) {
      const double step = std::max(t[i] / rays_.options.steps, min_step_);
      const double next = t[i] - step;
      if (next <= 0.0) return rays_.Lose(i);
      if (Inside(i, rays_.PointAt(i, next))) {
        // First entry: back one step (stay at t) and continue with the fine step.
        const Eigen::Vector3d p = rays_.PointAt(i, t[i]);
        const Eigen::Vector3d toward = -rays_.topology->directions[i];
        double pixels_per_metre = 0;
        for (const HullView& view : rays_.hull->views) {
          const Eigen::Vector3d h0 = view.M * p + view.m;
          if (h0.z() > 1e-12)
            pixels_per_metre = std::max(pixels_per_metre, HullAccess::Impl::ImageSpeed(h0, view.M * toward));
        }
        fine_[i] = pixels_per_metre > 0 ? rays_.options.tolerance_px / pixels_per_metre : min_step_;
        if (fine_[i] >= step) return rays_.Fix(i, next);  // the coarse step was already fine enough
        rays_.states[i] = PointState::kEntered;
      } else {
        t[i] = next;
        rays_.positions[i] = rays_.PointAt(i, next);
      }
    } else {  // kEntered: fine steps until the second entry
      const double next = t[i] - fine_[i];
      if (next <= 0.0) return rays_.Lose(i);
      if (Inside(i, rays_.PointAt(i, next))) return rays_.Fix(i, next);
      t[i] = next;
      rays_.positions[i] = rays_.PointAt(i, next);
    }
  }

  CompressionRays& rays_;
  std::vector<double> fine_;   // fine step after the first entry
  std::vector<int> rejecter_;  // view that last showed the point outside (tested first)
  double min_step_ = 0;        // floor of the coarse step
};

}  // namespace

std::unique_ptr<CompressionAlgorithm> MakePaperCompression(CompressionRays& rays) {
  return std::make_unique<PaperCompression>(rays);
}

}  // namespace fvg
