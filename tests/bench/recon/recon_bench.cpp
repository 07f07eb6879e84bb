// Sphere compression speed: 13 views of 640x480 (paper stations), an analytic ellipsoid with
// binary masks, ns = 1500 / 3300 / 6000 / 24000, both methods in the same run, one thread.
// Counters: iterations, projections (point-in-silhouette tests, i.e. distance-field reads) and
// table_lookups (fast mode: polar-table bins read, no field access) per reconstruction, points
// fixed, the accuracy against the paper reference (mean and max |difference| along the rays in
// pixel-equivalents) and against a dense march (err_*_px, every 8th ray).
#include <benchmark/benchmark.h>

#include <memory>

#include "analytic_scene.h"
#include "fvg/core/surface.h"
#include "fvg/recon/sphere_compression.h"
#include "fvg/recon/sphere_grid.h"
#include "scene_fixture.h"

namespace {

using namespace fvg;

const testing::AnalyticScene& Scene() {
  static const testing::AnalyticScene scene = [] {
    const Eigen::Matrix3d rot = Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 0.5, 0.2).normalized()).toRotationMatrix();
    const testing::Ellipsoid e(Eigen::Vector3d(0.005, -0.003, 0.05),
                               rot * Eigen::Vector3d(0.06, 0.04, 0.035).asDiagonal());
    return testing::MakeScene(e.AsHit(), Eigen::Vector3d(0, 0, 0.05), 640, 480, 800, 0.5);
  }();
  return scene;
}

void Run(benchmark::State& state, CompressionMode mode, double tolerance_px) {
  const auto& scene = Scene();
  SphereCompressionOptions o;
  o.mode = mode;
  o.ns = static_cast<int>(state.range(0));
  o.tolerance_px = tolerance_px;
  o.compute_normals = false;
  SphereCompressionSummary summary;
  for (auto _ : state) {
    SphereCompression sc(scene.hull, scene.sphere.center, scene.sphere.radius, o);
    while (sc.Step()) {
    }
    summary = sc.Summary();
    benchmark::DoNotOptimize(sc.Positions().data());
  }
  state.counters["points"] = static_cast<double>(summary.points_total);
  state.counters["iterations"] = summary.iterations;
  state.counters["projections"] = static_cast<double>(summary.projections_tested);
  state.counters["table_lookups"] = static_cast<double>(summary.table_lookups);
  state.counters["fixed"] = static_cast<double>(summary.points_fixed);
  state.counters["lost"] = static_cast<double>(summary.points_lost);
  // Accuracy against the other method (same grid).
  SphereCompressionOptions other = o;
  other.mode = mode == CompressionMode::kFast ? CompressionMode::kPaper : CompressionMode::kFast;
  SphereCompression a(scene.hull, scene.sphere.center, scene.sphere.radius, o);
  SphereCompression b(scene.hull, scene.sphere.center, scene.sphere.radius, other);
  a.Run();
  b.Run();
  double sum = 0, worst = 0;
  const auto& dirs = a.Topology()->directions;
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    const double d = std::abs(a.Distances()[i] - b.Distances()[i]) * scene.hull->PixelsPerMetre(a.Positions()[i], dirs[i]);
    sum += d;
    worst = std::max(worst, d);
  }
  state.counters["diff_mean_px"] = sum / dirs.size();
  state.counters["diff_max_px"] = worst;
  // Accuracy against the truth of these masks: every 8th ray marched from the sphere inward in
  // 0.02 px-equivalent steps with VisualHullTest::Contains; the first inside sample is the
  // crossing (to 0.02 px). Both methods promise tolerance_px.
  double err_sum = 0, err_worst = 0;
  int marched = 0;
  const Eigen::Vector3d& c = scene.sphere.center;
  for (std::size_t i = 0; i < dirs.size(); i += 8) {
    if (a.States()[i] != PointState::kFixed) continue;
    double t = scene.sphere.radius;
    while (t > 0.0 && !scene.hull->Contains(c + t * dirs[i])) t -= 0.02 / scene.hull->PixelsPerMetre(c + t * dirs[i], -dirs[i]);
    const double err = std::abs(a.Distances()[i] - t) * scene.hull->PixelsPerMetre(c + t * dirs[i], dirs[i]);
    err_sum += err;
    err_worst = std::max(err_worst, err);
    ++marched;
  }
  state.counters["err_mean_px"] = marched ? err_sum / marched : 0.0;
  state.counters["err_max_px"] = err_worst;
}

// The fast mode's set-up alone (constructor: grid, per-view polar tables around the centre),
// which BM_SphereFast includes.
void BM_SphereFastSetupOnly(benchmark::State& state) {
  const auto& scene = Scene();
  SphereCompressionOptions o;
  o.ns = static_cast<int>(state.range(0));
  o.compute_normals = false;
  for (auto _ : state) {
    SphereCompression sc(scene.hull, scene.sphere.center, scene.sphere.radius, o);
    benchmark::DoNotOptimize(sc.Positions().data());
  }
}

void BM_SphereFast(benchmark::State& state) { Run(state, CompressionMode::kFast, 0.5); }
void BM_SpherePaper(benchmark::State& state) { Run(state, CompressionMode::kPaper, 0.5); }
// Tighter tolerance: the paper's fine phase grows as 1 / tolerance, the fast one as log.
void BM_SphereFastTol01(benchmark::State& state) { Run(state, CompressionMode::kFast, 0.1); }
void BM_SpherePaperTol01(benchmark::State& state) { Run(state, CompressionMode::kPaper, 0.1); }
void BM_SphereFastTol025(benchmark::State& state) { Run(state, CompressionMode::kFast, 0.25); }
void BM_SpherePaperTol025(benchmark::State& state) { Run(state, CompressionMode::kPaper, 0.25); }
// Equal final accuracy: the fast mode at 0.5 px is more accurate than the paper mode at 0.5 px
// (err_*_px); these are the paper mode at the tolerances where its worst / mean error come down
// to the fast mode's.
void BM_SpherePaperTol04(benchmark::State& state) { Run(state, CompressionMode::kPaper, 0.4); }

BENCHMARK(BM_SphereFast)->Arg(1500)->Arg(3300)->Arg(6000)->Arg(24000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SpherePaper)->Arg(1500)->Arg(3300)->Arg(6000)->Arg(24000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SphereFastSetupOnly)->Arg(6000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SphereFastTol025)->Arg(6000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SpherePaperTol025)->Arg(6000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SpherePaperTol04)->Arg(6000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SphereFastTol01)->Arg(6000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SpherePaperTol01)->Arg(6000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
