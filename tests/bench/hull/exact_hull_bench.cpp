// Exact hull speed (target: 13 views of a YCB object at 640x480 in <= 1 s, one core).
//   FVG_BENCH_DATASET=DIR  a dataset folder with masks (e.g. fvg-render --object mug_visual.obj);
//   FVG_BENCH_VIEWS=0,3,5  only these views of that dataset (same bounding sphere);
//   without it: 13 analytic sphere silhouettes at 640x480 (paper stations).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <sstream>
#include <string>

#include "../../hull/synthetic_views.h"
#include "fvg/eval/evaluation.h"
#include "fvg/hull/exact_hull.h"
#include "fvg/hull/voxel_carving.h"
#include "fvg/io/dataset.h"
#include "fvg/io/image_io.h"
#include "fvg/recon/sphere_setup.h"

namespace {

struct Input {
  std::vector<fvg::Camera> cameras;
  std::vector<cv::Mat> masks;
  fvg::AxisBox box;
  std::string name;
};

const Input& GetInput() {
  static std::unique_ptr<Input> in;
  if (in) return *in;
  in = std::make_unique<Input>();
  if (const char* dir = std::getenv("FVG_BENCH_DATASET")) {
    // The same inputs as fvg-eval (also datasets whose sphere comes from the importer, DTU).
    const fvg::EvalInputs e = fvg::LoadEvalInputs(dir, fvg::EvalOptions{});
    in->cameras = e.cameras;
    in->masks = e.masks;
    // FVG_BENCH_VIEWS=0,3,5: only these views (to isolate a configuration).
    if (const char* list = std::getenv("FVG_BENCH_VIEWS")) {
      std::vector<fvg::Camera> cams;
      std::vector<cv::Mat> masks;
      std::stringstream ss(list);
      std::string item;
      while (std::getline(ss, item, ',')) {
        const std::size_t i = std::stoul(item);
        cams.push_back(in->cameras.at(i));
        masks.push_back(in->masks.at(i));
      }
      in->cameras = cams;
      in->masks = masks;
    }
    in->box = fvg::AxisBox::AroundSphere(e.center, e.radius);
    in->name = dir;
  } else {
    const Eigen::Vector3d c(0, 0, 0.05);
    in->cameras = fvg::testing::Stations(c, 0.4, 4, 8, 640, 480, 800.0);
    for (const auto& cam : in->cameras) in->masks.push_back(fvg::testing::SphereMask(cam, c, 0.05));
    in->box = fvg::AxisBox::AroundSphere(c, 0.06);
    in->name = "sphere";
  }
  return *in;
}

std::vector<fvg::ViewPolygons> Polygons(const Input& in) {
  std::vector<fvg::ViewPolygons> views;
  for (std::size_t i = 0; i < in.cameras.size(); ++i) views.push_back(fvg::PolygonsFromMask(in.cameras[i], in.masks[i]));
  return views;
}

void BM_Polygons(benchmark::State& state) {
  const Input& in = GetInput();
  for (auto _ : state) benchmark::DoNotOptimize(Polygons(in));
}
BENCHMARK(BM_Polygons)->Unit(benchmark::kMillisecond);

// FNV-1a of the sorted vertex coordinates' bits, 48 bits (exact in a double counter): equal
// meshes of two runs / code versions / `direct` settings give equal values.
double VertexSetHash(const fvg::TriangleMesh& mesh) {
  std::vector<std::array<double, 3>> v;
  for (const Eigen::Vector3d& p : mesh.vertices) v.push_back({p.x(), p.y(), p.z()});
  std::sort(v.begin(), v.end());
  std::uint64_t h = 1469598103934665603ull;
  for (const auto& p : v)
    for (double c : p) {
      std::uint64_t bits = 0;
      std::memcpy(&bits, &c, sizeof bits);
      for (int b = 0; b < 8; ++b) {
        h ^= (bits >> (8 * b)) & 0xffu;
        h *= 1099511628211ull;
      }
    }
  return static_cast<double>(h >> 16);
}

void BM_ExactHullFaces(benchmark::State& state) {
  const Input& in = GetInput();
  const auto views = Polygons(in);
  fvg::ExactHullOptions o;
  o.num_threads = static_cast<int>(state.range(0));
  o.direct_exact_points = state.range(1) != 0;  // 0: the session-2 lazy DAG points
  fvg::ExactHullSummary s;
  fvg::TriangleMesh mesh;
  for (auto _ : state) {
    mesh = fvg::ComputeExactVisualHull(views, in.box, o, &s);
    benchmark::DoNotOptimize(mesh);
  }
  state.counters["faces"] = static_cast<double>(s.num_faces);
  state.counters["vertex_set_hash"] = VertexSetHash(mesh);
  state.counters["polygon_edges"] = static_cast<double>(s.polygon_edges);
  state.counters["closed"] = s.Ok() ? 1 : 0;
  state.counters["open_edges"] = static_cast<double>(s.open_edges);
  state.counters["volume_mm3"] = s.volume * 1e9;
  state.SetLabel(in.name);
}
// Args: threads, direct exact points (1) or lazy construction DAGs (0).
BENCHMARK(BM_ExactHullFaces)
    ->ArgNames({"threads", "direct"})
    ->Args({1, 1})
    ->Args({2, 1})
    ->Args({1, 0})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);

void BM_ExactHullCorefinement(benchmark::State& state) {
  const Input& in = GetInput();
  const auto views = Polygons(in);
  fvg::ExactHullOptions o;
  o.algorithm = fvg::ExactHullAlgorithm::kCorefinement;
  fvg::ExactHullSummary s;
  for (auto _ : state) benchmark::DoNotOptimize(fvg::ComputeExactVisualHull(views, in.box, o, &s));
  state.counters["faces"] = static_cast<double>(s.num_faces);
  state.SetLabel(in.name);
}
BENCHMARK(BM_ExactHullCorefinement)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_VoxelCarving(benchmark::State& state) {
  const Input& in = GetInput();
  const fvg::VisualHullTest hull(in.cameras, in.masks);
  fvg::VoxelCarvingOptions o;
  o.resolution = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(fvg::CarveVoxels(hull, in.box, o));
}
BENCHMARK(BM_VoxelCarving)->Arg(64)->Arg(128)->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
