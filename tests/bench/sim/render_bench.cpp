// Rays per second of the CGAL-AABB-tree renderer at 640x480: a 16k-triangle sphere and the YCB
// mug (when ../shared/datasets is there), framed so the object fills a large part of the image,
// on one thread and on all cores. Also the tree build time.
#include <benchmark/benchmark.h>

#include <ctime>
#include <filesystem>

#include "fvg/sim/objects.h"
#include "fvg/sim/render_dataset.h"
#include "fvg/sim/renderer.h"
#include "fvg/sim/stations.h"

namespace {

fvg::Scene MakeScene(const std::string& object) {
  fvg::Scene scene;
  if (object == "mug") {
    const std::filesystem::path mug =
        std::filesystem::path(FVG_SHARED_DATASETS) / "meshes/ycb/025_mug/mug_visual.obj";
    scene.object = fvg::MakeObject(mug.string(), {});
  } else {
    fvg::ObjectOptions options;
    options.resolution = 128;  // 16 128 triangles
    scene.object = fvg::MakeObject("sphere", options);
  }
  scene.texture.kind = fvg::TextureKind::kNoise;
  return scene;
}

void RenderViews(benchmark::State& state, const std::string& object, int threads, double distance = 0.4) {
  if (object == "mug" &&
      !std::filesystem::exists(std::filesystem::path(FVG_SHARED_DATASETS) / "meshes/ycb/025_mug/mug_visual.obj")) {
    state.SkipWithError("shared mug mesh not found");
    return;
  }
  const fvg::Scene scene = MakeScene(object);
  const fvg::Renderer renderer(scene);
  const fvg::CameraIntrinsics k = fvg::DefaultIntrinsics(640, 480, 800);
  const Eigen::Vector3d lo = scene.object.BoundingMin(), hi = scene.object.BoundingMax();
  fvg::StationOptions station_options;  // 13 paper views
  station_options.distance = station_options.top_distance = distance;
  const auto stations = fvg::PaperStations(station_options, 0.5 * (lo + hi));
  fvg::RenderOptions options;
  options.threads = threads;
  std::size_t rays = 0, object_pixels = 0, view = 0;
  // Process CPU time (all threads): rays per CPU-second is the per-core speed, robust to other
  // jobs on a shared machine; rays_per_s (wall clock) is what a user waits for.
  const std::clock_t cpu_start = std::clock();
  for (auto _ : state) {
    const auto rendered = renderer.RenderView({k, stations[view % stations.size()].cam_from_world}, options);
    rays += rendered.rays_cast;
    object_pixels += rendered.object_pixels;
    ++view;
    benchmark::DoNotOptimize(rendered.image.data);
  }
  const double cpu_seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  state.counters["rays_per_cpu_s"] = cpu_seconds > 0 ? static_cast<double>(rays) / cpu_seconds : 0.0;
  state.counters["rays_per_s"] = benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
  state.counters["object_fraction"] = static_cast<double>(object_pixels) / std::max<std::size_t>(1, rays);
  state.counters["triangles"] = static_cast<double>(scene.object.faces.size());
}

void BM_RenderSphere16k_1Thread(benchmark::State& s) { RenderViews(s, "sphere", 1); }
void BM_RenderSphere16k_AllCores(benchmark::State& s) { RenderViews(s, "sphere", 0); }
// Close-up (0.15 m): the sphere fills most of the image, so nearly every ray traverses the tree.
void BM_RenderSphere16kCloseUp_1Thread(benchmark::State& s) { RenderViews(s, "sphere", 1, 0.15); }
void BM_RenderSphere16kCloseUp_AllCores(benchmark::State& s) { RenderViews(s, "sphere", 0, 0.15); }
void BM_RenderMug_1Thread(benchmark::State& s) { RenderViews(s, "mug", 1); }
void BM_RenderMug_AllCores(benchmark::State& s) { RenderViews(s, "mug", 0); }
BENCHMARK(BM_RenderSphere16k_1Thread)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(13);
BENCHMARK(BM_RenderSphere16k_AllCores)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(13);
BENCHMARK(BM_RenderSphere16kCloseUp_1Thread)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(13);
BENCHMARK(BM_RenderSphere16kCloseUp_AllCores)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(13);
BENCHMARK(BM_RenderMug_1Thread)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(13);
BENCHMARK(BM_RenderMug_AllCores)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(13);

void BM_BuildTree(benchmark::State& state) {
  const fvg::Scene scene = MakeScene("sphere");
  for (auto _ : state) {
    fvg::Renderer renderer(scene);
    benchmark::DoNotOptimize(&renderer);
  }
  state.counters["triangles"] = static_cast<double>(scene.object.faces.size());
}
BENCHMARK(BM_BuildTree)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
