// Speed of the bundle-adjustment stage on synthetic tracks (13 paper stations, 800 points).
#include <benchmark/benchmark.h>

#include "../../calib/synthetic_scene.h"
#include "fvg/calib/pose_refinement.h"

namespace {

void BM_RefinePosesFromTracks(benchmark::State& state) {
  using namespace fvg::testing;
  const auto truth = StationCameras(fvg::DefaultIntrinsics(), 4, 8);
  const auto scene = MakeSyntheticScene(truth, static_cast<int>(state.range(0)) / 2,
                                        static_cast<int>(state.range(0)) / 2, 0.3, 1);
  const auto given = PerturbCameras(truth, 1.0, 0.005, 0.5, 0.0025, 2);
  fvg::PoseRefinementOptions options;
  for (auto _ : state) {
    auto result = fvg::RefinePosesFromTracks(given, scene.tracks, options);
    benchmark::DoNotOptimize(result);
  }
  state.SetLabel(std::to_string(scene.tracks.size()) + " tracks");
}
BENCHMARK(BM_RefinePosesFromTracks)->Arg(400)->Arg(1600)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
