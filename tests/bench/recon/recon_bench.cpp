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
#include "fvg/recon/sphere_setup.h"
#include "fvg/io/dataset.h"
#include "fvg/io/image_io.h"
#include "scene_fixture.h"

#include <tbb/global_control.h>

#include <cstdlib>
#include <opencv2/core/utility.hpp>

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

// The reconstruction set-up from masks in memory to a ready hull test, centre and verified
// sphere (PrepareSphereSetup: per-view centroid and contours, the hull test's per-view fields,
// centroid rays, verified sphere, deepest point, the sphere around it), as fvg-reconstruct's
// setup_ms reports it. First arg 0: the default construction; 1: the reference construction of
// the per-view fields over the whole image (VisualHullTestOptions::dense_fields), in the same run.
struct SetupInput {
  std::vector<Camera> cameras;
  std::vector<cv::Mat> masks;
  std::vector<std::string> names;
};

void TimeSetup(benchmark::State& state, const SetupInput& in) {
  SphereSetupOptions o;
  o.hull.dense_fields = state.range(0) != 0;
  // Arg 1: threads (TBB and OpenCV). With 1 the CPU time column is all the work, which a loaded
  // machine changes far less than the wall time.
  const int threads = static_cast<int>(state.range(1));
  const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  const int opencv_threads = cv::getNumThreads();
  cv::setNumThreads(threads);
  SphereSetup s;
  for (auto _ : state) {
    s = PrepareSphereSetup(in.cameras, in.masks, in.names, o);
    benchmark::DoNotOptimize(s.center.data());
  }
  state.counters["views"] = static_cast<double>(in.cameras.size());
  state.counters["hull_test_ms"] = s.times.hull_test;
  state.counters["deepest_point_ms"] = s.times.deepest_point;
  state.counters["masks_ms"] = s.times.masks;
  state.counters["spheres_ms"] = s.times.first_sphere + s.times.center_sphere;
  state.counters["inside_mm"] = s.center_inside_distance * 1000;
  cv::setNumThreads(opencv_threads);
}

SetupInput FromScene(const testing::AnalyticScene& scene) {
  SetupInput in;
  in.cameras = scene.cameras;
  in.masks = scene.masks;
  for (std::size_t i = 0; i < scene.masks.size(); ++i) in.names.push_back("view" + std::to_string(i));
  return in;
}

// 13 views 640x480 at the paper stations, f = 800 (the compression benchmarks' scene).
void BM_Setup(benchmark::State& state) {
  static const SetupInput in = FromScene(Scene());
  TimeSetup(state, in);
}

// Large silhouettes: the same ellipsoid and stations at f = 1400, so the object fills most of
// each 640x480 image's height (as the Middlebury dino at f = 3310 does).
void BM_SetupHighFocal(benchmark::State& state) {
  static const SetupInput in = [] {
    const Eigen::Matrix3d rot = Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 0.5, 0.2).normalized()).toRotationMatrix();
    const testing::Ellipsoid e(Eigen::Vector3d(0.005, -0.003, 0.05),
                               rot * Eigen::Vector3d(0.06, 0.04, 0.035).asDiagonal());
    return FromScene(testing::MakeScene(e.AsHit(), Eigen::Vector3d(0, 0, 0.05), 640, 480, 1400, 0.5));
  }();
  TimeSetup(state, in);
}

// A dataset folder with masks named by FVG_BENCH_SETUP_DATASET (e.g. the Middlebury dino after
// fvg-import and fvg-silhouettes); skipped without it.
void BM_SetupDataset(benchmark::State& state) {
  const char* path = std::getenv("FVG_BENCH_SETUP_DATASET");
  if (!path) {
    state.SkipWithError("set FVG_BENCH_SETUP_DATASET to a dataset folder with masks");
    return;
  }
  static const SetupInput in = [path] {
    const Dataset d = ReadDataset(path);
    SetupInput r;
    r.cameras = d.GivenCameras();
    for (std::size_t i = 0; i < d.views.size(); ++i) {
      r.masks.push_back(ReadViewMask(d, i));
      r.names.push_back(d.views[i].name);
    }
    return r;
  }();
  TimeSetup(state, in);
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
// {construction: 0 default, 1 dense reference; threads}
#define FVG_SETUP_ARGS ->Args({0, 1})->Args({1, 1})->Args({0, 2})->Args({1, 2})->Unit(benchmark::kMillisecond)->UseRealTime()
BENCHMARK(BM_Setup) FVG_SETUP_ARGS;
BENCHMARK(BM_SetupHighFocal) FVG_SETUP_ARGS;
BENCHMARK(BM_SetupDataset) FVG_SETUP_ARGS;
BENCHMARK(BM_SpherePaperTol01)->Arg(6000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
