// Threaded against lock-step on the same input: time to the final grasp and the final grasp's
// indices (as counters). The input is rendered once per object (640 x 480, the paper's 13
// stations) and silhouetted by blob analysis, exactly as fvg-run does; each iteration then runs
// a fresh sphere compression and planner.
//   pipeline_bench --benchmark_filter=ModeComparison --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <map>

#include "fvg/grasp/planner.h"
#include "fvg/hand/hand.h"
#include "fvg/io/image_io.h"
#include "fvg/pipeline/concurrent.h"
#include "fvg/pipeline/pipeline.h"
#include "fvg/recon/center.h"
#include "fvg/recon/sphere_compression.h"
#include "fvg/sim/objects.h"
#include "fvg/sim/render_dataset.h"
#include "fvg/sim/renderer.h"
#include "fvg/sim/stations.h"

namespace fvg {
namespace {

struct Input {
  std::shared_ptr<const VisualHullTest> hull;
  BoundingSphere sphere;
};

const Input& InputFor(const std::string& object) {
  static std::map<std::string, Input> cache;
  auto it = cache.find(object);
  if (it != cache.end()) return it->second;
  Scene scene;
  scene.object = MakeObject(object);
  const Renderer renderer(std::move(scene));
  const Eigen::Vector3d center = 0.5 * (renderer.scene().object.BoundingMin() + renderer.scene().object.BoundingMax());
  std::vector<Camera> cameras;
  std::vector<cv::Mat> masks;
  std::vector<Eigen::Vector2d> centroids;
  std::vector<std::vector<Eigen::Vector2d>> contours;
  for (const Station& s : PaperStations(StationOptions{}, center)) {
    const Camera camera{DefaultIntrinsics(), s.cam_from_world};
    const Silhouette sil = ExtractSilhouette(renderer.RenderView(camera).image, CenteringOptions::DefaultSilhouette());
    cameras.push_back(camera);
    masks.push_back(sil.mask);
    centroids.push_back(sil.centroid);
    std::vector<Eigen::Vector2d> outer;
    for (const auto& c : sil.contours)
      if (!c.is_hole) outer.insert(outer.end(), c.points.begin(), c.points.end());
    contours.push_back(outer);
  }
  Input input;
  const Eigen::Vector3d c = TriangulateCentroidRays(cameras, centroids);
  input.sphere = EstimateBoundingSphere(VisualHullTest(cameras, masks), c, contours);
  input.hull = std::make_shared<const VisualHullTest>(cameras, masks, [] {
    VisualHullTestOptions o;
    o.support_plane = Eigen::Vector4d(0, 0, 1, 0);  // the table z = 0
    return o;
  }());
  return cache.emplace(object, std::move(input)).first->second;
}

class Consumer : public SurfaceConsumer {
 public:
  explicit Consumer(LocalGraspPlanner* p) : planner_(p) {}
  void Initialize(std::shared_ptr<const SurfaceSnapshot> s) override { planner_->Initialize(*s); }
  void Update(std::shared_ptr<const SurfaceSnapshot> s) override {
    if (!planner_->Finished()) planner_->Update(*s);
  }

 private:
  LocalGraspPlanner* planner_;
};

void ModeComparison(benchmark::State& state, const std::string& object, ExecutionMode mode) {
  const Input& input = InputFor(object);
  SphereCompressionOptions compression;
  compression.ns = static_cast<int>(state.range(0));
  double to_grasp = 0, cei = 0, eegi = 0, area = 0, eps = 0, updates = 0, published = 0;
  for (auto _ : state) {
    SphereCompression recon(input.hull, input.sphere.center, input.sphere.radius, compression);
    LocalGraspPlanner planner(MakeTriFingerHand());
    SphereCompressionProducer producer(&recon);
    Consumer consumer(&planner);
    ConcurrentOptions options;
    options.mode = mode;
    options.keep_snapshots = false;
    const ConcurrentStats stats = RunReconstructionAndPlanning(producer, consumer, options);
    const auto& g = planner.Result().grasp;
    to_grasp += stats.time_to_final_grasp_ms;
    cei += g.geometry.cei_deg;
    eegi += g.geometry.eegi_deg;
    area += g.geometry.prism_area * 1e4;
    eps += g.wrench.epsilon_l1;
    updates += stats.planner_updates;
    published += stats.snapshots_published;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["to_grasp_ms"] = to_grasp / n;
  state.counters["cei_deg"] = cei / n;
  state.counters["eegi_deg"] = eegi / n;
  state.counters["prism_cm2"] = area / n;
  state.counters["eps_l1"] = eps / n;
  state.counters["planner_updates"] = updates / n;
  state.counters["snapshots"] = published / n;
}

BENCHMARK_CAPTURE(ModeComparison, sphere_threaded, std::string("sphere"), ExecutionMode::kThreaded)
    ->Arg(1500)->Arg(6000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(ModeComparison, sphere_lockstep, std::string("sphere"), ExecutionMode::kLockStep)
    ->Arg(1500)->Arg(6000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(ModeComparison, prism_threaded, std::string("smooth-prism"), ExecutionMode::kThreaded)
    ->Arg(1500)->Arg(6000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(ModeComparison, prism_lockstep, std::string("smooth-prism"), ExecutionMode::kLockStep)
    ->Arg(1500)->Arg(6000)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace fvg

BENCHMARK_MAIN();
