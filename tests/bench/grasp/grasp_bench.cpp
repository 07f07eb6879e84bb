// Planning time per snapshot and in total (stage 8), plus the pieces: CLIK, PCL normals,
// epsilon (qhull), the global search. Surfaces: the smooth prism / sphere sampled on the
// cube-sphere grid, a compression replay of 30 snapshots.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <ctime>

#include "fvg/grasp/global_search.h"
#include "fvg/grasp/normals.h"
#include "fvg/grasp/planner.h"
#include "fvg/grasp/synthetic.h"

namespace fvg {
namespace {

AnalyticShape Prism() { return AnalyticShape::SmoothPrism(Eigen::Vector3d(0, 0, 0.06), 0.04, 0.02, 0.06); }

double ThreadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * t.tv_sec + 1e-6 * t.tv_nsec;
}

// range(0) = grid resolution N (ns = 6 N^2): 16 -> 1536, 23 -> 3174, 32 -> 6144; range(1) = the
// objective (0 lexicographic, the default; 1 paper-area; 2 penalized). Counters: per Update, the
// thread's CPU time (mean and max over the snapshots; the shared machine's wall time is in
// ms_per_snapshot_wall) and the final grasp's indices, so that runs can be compared.
void BM_PlanCompressionReplay(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto sequence = MakeCompressionSequence(SampleShapeSnapshot(Prism(), MakeSphereGridTopology(n)),
                                                1.15 * Prism().MaxRadius(), 30);
  LocalPlannerOptions options;
  options.objective = static_cast<PlannerObjective>(state.range(1));
  double cpu_mean = 0, cpu_max = 0, wall_mean = 0;
  int snapshots = 0;
  Grasp grasp;
  for (auto _ : state) {
    LocalGraspPlanner planner(MakeTriFingerHand(), options);
    planner.Initialize(sequence.front());
    cpu_mean = cpu_max = 0;
    for (const auto& s : sequence) {
      const double start = ThreadCpuMs();
      planner.Update(s);
      const double cpu = ThreadCpuMs() - start;
      cpu_mean += cpu;
      cpu_max = std::max(cpu_max, cpu);
      if (planner.Finished()) break;
    }
    const auto& r = planner.Result();
    snapshots = r.snapshots;
    cpu_mean /= snapshots;
    wall_mean = 0;
    for (double t : r.step_time_ms) wall_mean += t;
    wall_mean /= r.step_time_ms.size();
    grasp = r.grasp;
    benchmark::DoNotOptimize(r.grasp.geometry.prism_area);
  }
  state.SetLabel(ToString(options.objective));
  state.counters["ns"] = 6.0 * n * n;
  state.counters["snapshots"] = snapshots;
  state.counters["ms_per_snapshot_cpu"] = cpu_mean;
  state.counters["ms_per_snapshot_cpu_max"] = cpu_max;
  state.counters["ms_per_snapshot_wall"] = wall_mean;
  state.counters["cei"] = grasp.geometry.cei_deg;
  state.counters["eegi"] = grasp.geometry.eegi_deg;
  state.counters["contact0"] = grasp.contacts.empty() ? -1 : grasp.contacts[0].grid_index;
}
BENCHMARK(BM_PlanCompressionReplay)
    ->ArgsProduct({{16, 23, 32}, {0}})
    ->Args({32, 1})
    ->Args({32, 2})
    ->Unit(benchmark::kMillisecond);

void BM_ClikSolve(benchmark::State& state) {
  const HandModel hand = MakeTriFingerHand();
  const Rigid3d palm = PalmPoseAt(Eigen::Vector3d(0, 0, 0.06), 0.0, 0.11);
  const Eigen::Vector3d target = FingertipPosition(hand.fingers[0], palm, Eigen::Vector3d(0.1, -0.5, 1.2));
  const Eigen::VectorXd seed = Eigen::Vector3d(0.05, -0.45, 1.1);  // a neighbour's solution
  int iterations = 0;
  for (auto _ : state) {
    const IkResult r = SolveFingerIk(hand.fingers[0], palm, target, seed);
    iterations = r.iterations;
    benchmark::DoNotOptimize(r.joints);
  }
  state.counters["clik_iterations"] = iterations;
}
BENCHMARK(BM_ClikSolve)->Unit(benchmark::kMicrosecond);

void BM_PclNormalsWholeSurface(benchmark::State& state) {
  const SurfaceSnapshot s = SampleShapeSnapshot(Prism(), MakeSphereGridTopology(static_cast<int>(state.range(0))));
  for (auto _ : state) benchmark::DoNotOptimize(EstimateOutwardNormals(s.positions, s.topology->directions));
  state.counters["ns"] = static_cast<double>(s.positions.size());
}
BENCHMARK(BM_PclNormalsWholeSurface)->Arg(32)->Unit(benchmark::kMillisecond);

void BM_EpsilonL1(benchmark::State& state) {
  std::vector<Eigen::Vector3d> p, n;
  for (int k = 0; k < 3; ++k) {
    const double a = k * 2 * M_PI / 3;
    n.emplace_back(std::cos(a), std::sin(a), 0.1 * k);
    n.back().normalize();
    p.push_back(0.05 * n.back());
  }
  WrenchQualityOptions options;
  options.cone_edges = static_cast<int>(state.range(0));
  options.torque_scale = 0.05;  // the contacts' radius
  for (auto _ : state) benchmark::DoNotOptimize(EvaluateWrenchQuality(p, n, Eigen::Vector3d::Zero(), options));
}
BENCHMARK(BM_EpsilonL1)->Arg(4)->Arg(8)->Arg(16)->Unit(benchmark::kMicrosecond);

void BM_GlobalSearch(benchmark::State& state) {
  const SurfaceSnapshot s = SampleShapeSnapshot(Prism(), MakeSphereGridTopology(static_cast<int>(state.range(0))));
  const auto sequence = MakeCompressionSequence(s, 1.15 * Prism().MaxRadius(), 1);
  LocalGraspPlanner planner(MakeTriFingerHand());
  planner.Initialize(sequence.front());
  const Rigid3d palm = planner.Result().palm.world_from_palm;
  long long triples = 0;
  for (auto _ : state) {
    const GlobalSearchResult r = GlobalGraspSearch(planner.hand(), palm, sequence.back(), planner.options());
    triples = r.combinations_evaluated;
    benchmark::DoNotOptimize(r.best.score);
  }
  state.counters["ns"] = static_cast<double>(s.positions.size());
  state.counters["triples"] = static_cast<double>(triples);
}
BENCHMARK(BM_GlobalSearch)->Arg(32)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace fvg

BENCHMARK_MAIN();
