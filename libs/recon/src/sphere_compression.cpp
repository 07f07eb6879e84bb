// Sphere compression's public interface: the options, the shared rays (compression_rays.h) and
// the step loop; the two modes are paper_compression.cpp and fast_compression.cpp.
#include "fvg/recon/sphere_compression.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "fvg/core/error.h"
#include "fvg/core/limits.h"
#include "fvg/core/progress.h"
#include "fvg/recon/sphere_grid.h"
#include "compression_rays.h"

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

struct SphereCompression::Impl {
  CompressionRays rays;  // before `algorithm`, which holds a reference to it
  std::unique_ptr<CompressionAlgorithm> algorithm;
  int iteration = 0;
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
  CompressionRays& rays = impl_->rays;
  rays.hull_owner = std::move(hull);
  rays.hull = &HullAccess::Get(*rays.hull_owner);
  rays.options = options;
  rays.center = center;
  rays.radius = radius;
  rays.num_views = static_cast<int>(rays.hull->views.size());
  rays.ignore_unseen = rays.hull->options.outside_image == OutsideImagePolicy::kIgnoreView;
  const int n = options.grid_resolution > 0 ? options.grid_resolution : CubeSphereResolutionForCount(options.ns);
  rays.topology = MakeSharedCubeSphereTopology(n);
  const std::size_t count = rays.topology->size();
  rays.positions.resize(count);
  for (std::size_t i = 0; i < count; ++i) rays.positions[i] = center + radius * rays.topology->directions[i];
  rays.states.assign(count, PointState::kMoving);
  rays.t.assign(count, radius);
  rays.active = count;
  impl_->algorithm = options.mode == CompressionMode::kPaper ? MakePaperCompression(rays) : MakeFastCompression(rays);
  rays.summary.mode = options.mode;
  rays.summary.points_total = count;
  rays.summary.points_moving = count;
  rays.summary.time_ms = watch.ElapsedMs();
}

SphereCompression::~SphereCompression() = default;

const std::vector<PolarTable>* CompressionAccess::PolarTables(const SphereCompression& compression) {
  return compression.impl_->algorithm->PolarTables();
}

bool SphereCompression::Step() {
  Impl& m = *impl_;
  CompressionRays& rays = m.rays;
  SphereCompressionSummary& summary = rays.summary;
  if (summary.Finished()) return false;
  Stopwatch watch;
  if (rays.active > 0) {
    m.algorithm->Iterate();
    ++m.iteration;
  }
  summary.iterations = m.iteration;
  summary.points_moving = rays.active;
  if (rays.active == 0) {
    summary.termination = CompressionTermination::kAllFixedOrLost;
  } else if (m.iteration >= rays.options.max_iterations) {
    summary.termination = CompressionTermination::kMaxIterations;
  }
  summary.time_ms += watch.ElapsedMs();
  if (summary.Finished()) {
    std::ostringstream os;
    os << ToString(summary.termination) << " after " << m.iteration << " iterations: " << summary.points_fixed
       << " fixed, " << summary.points_lost << " lost, " << summary.points_moving << " still moving";
    summary.message = os.str();
    return false;
  }
  return true;
}

bool SphereCompression::Done() const { return impl_->rays.summary.Finished(); }

std::shared_ptr<const SurfaceSnapshot> SphereCompression::Snapshot() const {
  const Impl& m = *impl_;
  const CompressionRays& rays = m.rays;
  auto s = std::make_shared<SurfaceSnapshot>();
  s->iteration = m.iteration;
  s->final = rays.summary.Finished();
  s->center = rays.center;
  s->topology = rays.topology;
  s->positions = rays.positions;
  s->states = rays.states;
  if (rays.options.compute_normals) {
    const std::size_t count = rays.positions.size();
    s->normals.resize(count);
    std::vector<bool> usable(count);
    for (std::size_t i = 0; i < count; ++i) usable[i] = rays.states[i] == PointState::kFixed;
    for (std::size_t i = 0; i < count; ++i) {
      const Eigen::Vector3d& radial = rays.topology->directions[i];
      s->normals[i] = usable[i] ? GridNormal(*rays.topology, rays.positions, static_cast<int>(i), usable, radial) : radial;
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
  return impl_->rays.summary;
}

const SphereCompressionSummary& SphereCompression::Summary() const { return impl_->rays.summary; }
std::shared_ptr<const SurfaceTopology> SphereCompression::Topology() const { return impl_->rays.topology; }
const Eigen::Vector3d& SphereCompression::Center() const { return impl_->rays.center; }
double SphereCompression::Radius() const { return impl_->rays.radius; }
int SphereCompression::Iteration() const { return impl_->iteration; }
const std::vector<Eigen::Vector3d>& SphereCompression::Positions() const { return impl_->rays.positions; }
const std::vector<PointState>& SphereCompression::States() const { return impl_->rays.states; }
const std::vector<double>& SphereCompression::Distances() const { return impl_->rays.t; }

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
