// Exact hull speed: the three algorithms on the same polygons, and voxel carving.
//   FVG_BENCH_DATASET=DIR  a dataset folder with masks (e.g. fvg-render --object mug_visual.obj),
//                          loaded as fvg-eval loads it;
//   FVG_BENCH_VIEWS=0,3,5  only these views of that dataset (same bounding sphere);
//   FVG_BENCH_OUTSIDE=outside|inside  the polygons' outside-image policy (default inside);
//   FVG_BENCH_EXPORT=FILE  also write the polygons, cameras and box to FILE (fvg/hull/hull_input.h);
//   FVG_BENCH_HULL_INPUT=FILE  take polygons, cameras and box from such a file (hull benchmarks
//                          only; no masks);
//   FVG_BENCH_WRITE_MESH=FILE  write the viewing-edge hull's mesh (PLY, OBJ, ...);
//   without a dataset: 13 analytic sphere silhouettes at 640x480 (paper stations).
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
#include "fvg/eval/metrics.h"
#include "fvg/hull/exact_hull.h"
#include "fvg/hull/hull_input.h"
#include "fvg/hull/voxel_carving.h"
#include "fvg/io/dataset.h"
#include "fvg/io/image_io.h"
#include "fvg/io/mesh_io.h"
#include "fvg/recon/sphere_setup.h"

namespace {

struct Input {
  std::vector<fvg::Camera> cameras;
  std::vector<cv::Mat> masks;
  fvg::AxisBox box;
  std::string name;
  std::unique_ptr<fvg::ExactHullInput> file;  // FVG_BENCH_HULL_INPUT
};

std::vector<fvg::ViewPolygons> Polygons(const Input& in);

const Input& GetInput() {
  static std::unique_ptr<Input> in;
  if (in) return *in;
  in = std::make_unique<Input>();
  if (const char* file = std::getenv("FVG_BENCH_HULL_INPUT")) {
    in->file = std::make_unique<fvg::ExactHullInput>(fvg::ReadExactHullInput(file));
    in->box = in->file->box;
    for (const auto& v : in->file->views) in->cameras.push_back(v.camera);
    in->name = file;
    return *in;
  }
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
  if (const char* out = std::getenv("FVG_BENCH_EXPORT")) fvg::WriteExactHullInput(out, Polygons(*in), in->box);
  return *in;
}

std::vector<fvg::ViewPolygons> Polygons(const Input& in) {
  if (in.file) return in.file->views;
  fvg::SilhouettePolygonOptions po;
  if (const char* policy = std::getenv("FVG_BENCH_OUTSIDE")) po.outside_image = fvg::ParseOutsideImagePolicy(policy);
  std::vector<fvg::ViewPolygons> views;
  for (std::size_t i = 0; i < in.cameras.size(); ++i) views.push_back(fvg::PolygonsFromMask(in.cameras[i], in.masks[i], po));
  return views;
}

void BM_Polygons(benchmark::State& state) {
  const Input& in = GetInput();
  if (in.file) {
    state.SkipWithError("FVG_BENCH_HULL_INPUT has no masks");
    return;
  }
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

void Report(benchmark::State& state, const fvg::ExactHullSummary& s, const fvg::TriangleMesh& mesh, const Input& in) {
  state.counters["faces"] = static_cast<double>(s.num_faces);
  state.counters["vertices"] = static_cast<double>(s.num_vertices);
  state.counters["vertex_set_hash"] = VertexSetHash(mesh);
  state.counters["polygon_edges"] = static_cast<double>(s.polygon_edges);
  state.counters["closed"] = s.Ok() ? 1 : 0;
  state.counters["open_edges"] = static_cast<double>(s.open_edges);
  state.counters["volume_mm3"] = s.volume * 1e9;
  state.SetLabel(in.name + " " + fvg::ToString(s.status));
}

// Runs the hull with `o` on the input's polygons for every iteration; reports the last run.
fvg::TriangleMesh RunHull(benchmark::State& state, const fvg::ExactHullOptions& o, fvg::ExactHullSummary* s) {
  const Input& in = GetInput();
  const auto views = Polygons(in);
  fvg::TriangleMesh mesh;
  for (auto _ : state) {
    mesh = fvg::ComputeExactVisualHull(views, in.box, o, s);
    benchmark::DoNotOptimize(mesh);
  }
  Report(state, *s, mesh, in);
  return mesh;
}

void BM_ExactHullViewingEdges(benchmark::State& state) {
  fvg::ExactHullOptions o;
  o.algorithm = fvg::ExactHullAlgorithm::kViewingEdges;
  o.num_threads = static_cast<int>(state.range(0));
  fvg::ExactHullSummary s;
  const fvg::TriangleMesh mesh = RunHull(state, o, &s);
  if (const char* out = std::getenv("FVG_BENCH_WRITE_MESH")) fvg::WriteMesh(out, mesh);
  state.counters["viewing_edges"] = static_cast<double>(s.viewing_edges);
  state.counters["traced_edges"] = static_cast<double>(s.traced_edges);
  state.counters["exact_predicates"] = static_cast<double>(s.exact_predicates);
  state.counters["perturbed"] = static_cast<double>(s.perturbed_predicates);
}
BENCHMARK(BM_ExactHullViewingEdges)->ArgNames({"threads"})->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_ExactHullFaces(benchmark::State& state) {
  fvg::ExactHullOptions o;
  o.algorithm = fvg::ExactHullAlgorithm::kFaces;
  o.num_threads = static_cast<int>(state.range(0));
  o.direct_exact_points = state.range(1) != 0;  // 0: the lazy DAG points
  fvg::ExactHullSummary s;
  RunHull(state, o, &s);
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

// Voxel carving at resolution range(0) with range(1) bisection steps per surface vertex, one
// thread; counter on_hull = OnHullFraction (20k area samples, 1 px steps along the normals).
void BM_VoxelCarving(benchmark::State& state) {
  const Input& in = GetInput();
  if (in.file) {
    state.SkipWithError("FVG_BENCH_HULL_INPUT has no masks");
    return;
  }
  fvg::VisualHullTestOptions vo;
  if (const char* policy = std::getenv("FVG_BENCH_OUTSIDE")) vo.outside_image = fvg::ParseOutsideImagePolicy(policy);
  const fvg::VisualHullTest hull(in.cameras, in.masks, vo);
  fvg::VoxelCarvingOptions o;
  o.resolution = static_cast<int>(state.range(0));
  o.refine_steps = static_cast<int>(state.range(1));
  o.num_threads = 1;
  fvg::VoxelCarvingSummary s;
  fvg::TriangleMesh mesh;
  for (auto _ : state) {
    mesh = fvg::CarveVoxels(hull, in.box, o, &s);
    benchmark::DoNotOptimize(mesh);
  }
  state.counters["on_hull"] = fvg::OnHullFraction(mesh, hull);
  state.counters["triangles"] = static_cast<double>(s.num_faces);
  state.counters["closed"] = s.closed ? 1 : 0;
  state.counters["volume_mm3"] = s.mesh_volume * 1e9;
  state.counters["projections"] = static_cast<double>(s.projections);
}
BENCHMARK(BM_VoxelCarving)
    ->ArgNames({"resolution", "refine"})
    ->Args({64, 0})
    ->Args({64, 10})
    ->Args({128, 0})
    ->Args({128, 10})
    ->Args({256, 10})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace

int main(int argc, char** argv) {
  // The export does not wait for a benchmark to load the input.
  if (std::getenv("FVG_BENCH_EXPORT")) GetInput();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
