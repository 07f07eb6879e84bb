// The end-to-end latency and the two execution modes.
//
// BM_ImagesToGrasp: images in memory -> final grasp, as fvg-run runs it after the images are
// taken: blob-analysis silhouettes of every view, the set-up (hull test, centre, verified
// bounding sphere), then sphere compression || planning on two threads to the final grasp.
// The paper's 13 stations at 640 x 480 (f = 800), ns 6144, the table plane z = 0. Objects: the
// YCB mug and mustard bottle (skipped with a message when ../shared/datasets is absent) and the
// smooth prism. The images are rendered once per object; every iteration runs the whole path.
// Threaded (as fvg-run) and lock-step (the same grasp run after run). Counters: the stage
// breakdown in ms (means over the iterations) and the last iteration's final grasp (indices,
// CEI, EEGI, prism area), so that two builds can be compared (scripts/latency_ratio.sh runs this against another
// revision's build on the same inputs).
//   pipeline_bench --benchmark_filter=ImagesToGrasp --benchmark_repetitions=5
//
// ModeComparison: threaded against lock-step on the same hull test: time to the final grasp and
// the final grasp's indices (the input rendered and set up once; each iteration a fresh
// compression and planner).
//   pipeline_bench --benchmark_filter=ModeComparison --benchmark_repetitions=5
//
// Only interfaces that the pipeline has long had are used here, so that the same source builds
// against an older revision for the latency ratio.
#include <benchmark/benchmark.h>
#include <tbb/parallel_for.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <optional>

#include "fvg/core/progress.h"
#include "fvg/grasp/planner.h"
#include "fvg/hand/hand.h"
#include "fvg/pipeline/centering.h"
#include "fvg/pipeline/concurrent.h"
#include "fvg/recon/center.h"
#include "fvg/recon/multi_center.h"
#include "fvg/recon/sphere_compression.h"
#include "fvg/recon/sphere_setup.h"
#include "fvg/silhouette/silhouette.h"
#include "fvg/sim/objects.h"
#include "fvg/sim/render_dataset.h"
#include "fvg/sim/renderer.h"
#include "fvg/sim/stations.h"

namespace fvg {
namespace {

const Eigen::Vector4d kTable(0, 0, 1, 0);  // the table z = 0

std::filesystem::path SharedDatasets() {
  if (const char* env = std::getenv("FVG_SHARED_DATASETS")) return env;
  return FVG_SHARED_DATASETS_DIR;
}

// The object by name: a built-in shape, or a YCB mesh under ../shared/datasets/meshes/ycb
// (nullopt when that is absent).
std::optional<std::string> ObjectSource(const std::string& object) {
  if (IsBuiltinObject(object)) return object;
  const auto path = SharedDatasets() / "meshes" / "ycb" / object;
  if (!std::filesystem::exists(path)) return std::nullopt;
  return path.string();
}

// The images of the paper's 13 stations around the object's bounding-box centre.
struct Views {
  std::vector<Camera> cameras;
  std::vector<cv::Mat> images;
  std::vector<std::string> names;
};

const Views* ViewsFor(const std::string& object) {
  static std::map<std::string, std::optional<Views>> cache;
  auto it = cache.find(object);
  if (it != cache.end()) return it->second ? &*it->second : nullptr;
  const std::optional<std::string> source = ObjectSource(object);
  if (!source) {
    cache[object] = std::nullopt;
    return nullptr;
  }
  Scene scene;
  scene.object = MakeObject(*source);
  const Renderer renderer(std::move(scene));
  const Eigen::Vector3d center = 0.5 * (renderer.scene().object.BoundingMin() + renderer.scene().object.BoundingMax());
  Views views;
  for (const Station& s : PaperStations(StationOptions{}, center)) {
    const Camera camera{DefaultIntrinsics(), s.cam_from_world};
    views.cameras.push_back(camera);
    views.images.push_back(renderer.RenderView(camera).image);
    views.names.push_back("view" + std::to_string(views.names.size()));
  }
  return &*(cache[object] = std::move(views));
}

class TimedConsumer : public SurfaceConsumer {
 public:
  explicit TimedConsumer(LocalGraspPlanner* p) : planner_(p) {}
  void Initialize(std::shared_ptr<const SurfaceSnapshot> s) override {
    const Stopwatch watch;
    planner_->Initialize(*s);
    initialize_ms = watch.ElapsedMs();
  }
  void Update(std::shared_ptr<const SurfaceSnapshot> s) override {
    if (planner_->Finished()) return;
    const Stopwatch watch;
    planner_->Update(*s);
    last_update_ms = watch.ElapsedMs();
  }
  double initialize_ms = 0.0, last_update_ms = 0.0;

 private:
  LocalGraspPlanner* planner_;
};

void ImagesToGrasp(benchmark::State& state, const std::string& object) {
  const Views* views = ViewsFor(object);
  if (!views) {
    state.SkipWithError(("../shared/datasets/meshes/ycb/" + object + " is absent (set FVG_SHARED_DATASETS)").c_str());
    return;
  }
  const SilhouetteOptions silhouette = CenteringOptions::DefaultSilhouette();  // fvg-run's for rendered scenes
  SphereCompressionOptions compression;
  compression.ns = static_cast<int>(state.range(0));
  LocalPlannerOptions planner_options;
  planner_options.min_contact_height = kDefaultTableClearance;  // fvg-run with the table plane
  std::map<std::string, double> sum;
  Grasp grasp;
  std::string status;
  double updates = 0;
  for (auto _ : state) {
    const Stopwatch total;
    // Silhouettes of the images in memory.
    Stopwatch watch;
    std::vector<cv::Mat> masks(views->images.size());  // views in parallel, as fvg-run extracts them
    tbb::parallel_for(std::size_t{0}, masks.size(),
                      [&](std::size_t i) { masks[i] = ExtractSilhouette(views->images[i], silhouette).mask; });
    sum["silhouettes_ms"] += watch.ElapsedMs();
    // Hull test, centre (deepest point), verified bounding sphere.
    watch = Stopwatch();
    SphereSetupOptions setup_options;
    setup_options.hull.support_plane = kTable;
    const SphereSetup setup = PrepareSphereSetup(views->cameras, masks, views->names, setup_options);
    sum["setup_ms"] += watch.ElapsedMs();
    // Compression || planning, to the final grasp.
    watch = Stopwatch();
    MultiCenterCompression recon(setup.hull, setup.sphere.center, setup.sphere.radius, compression, CoverageOptions{});
    LocalGraspPlanner planner(MakeTriFingerHand(), planner_options);
    MultiCenterCompressionProducer producer(&recon);
    TimedConsumer consumer(&planner);
    ConcurrentOptions options;
    options.mode = state.range(1) ? ExecutionMode::kLockStep : ExecutionMode::kThreaded;
    options.keep_snapshots = false;
    const ConcurrentStats stats = RunReconstructionAndPlanning(producer, consumer, options);
    sum["reconstruction_and_planning_ms"] += watch.ElapsedMs();
    sum["latency_ms"] += total.ElapsedMs();
    sum["reconstruction_ms"] += stats.reconstruction_end_ms;
    sum["to_grasp_ms"] += stats.time_to_final_grasp_ms;
    sum["planner_busy_ms"] += stats.planner_busy_ms;
    sum["planner_initialize_ms"] += consumer.initialize_ms;
    sum["planner_final_update_ms"] += consumer.last_update_ms;
    grasp = planner.Result().grasp;
    status = ToString(planner.Result().status);
    updates = stats.planner_updates;
  }
  const double n = static_cast<double>(state.iterations());
  for (const auto& [name, value] : sum) state.counters[name] = value / n;
  state.counters["cei_deg"] = grasp.geometry.cei_deg;
  state.counters["eegi_deg"] = grasp.geometry.eegi_deg;
  state.counters["prism_cm2"] = grasp.geometry.prism_area * 1e4;
  for (std::size_t f = 0; f < grasp.contacts.size(); ++f)
    state.counters["contact" + std::to_string(f)] = grasp.contacts[f].grid_index;
  state.counters["planner_updates"] = updates;
  state.SetLabel(status);
}

// range(0) = ns; range(1) = 0: threaded (fvg-run's default: the planner takes the newest
// snapshot, so with several centres its grasp depends on timing), 1: lock-step (bit-identical
// run after run: the grasp to compare between builds).
#define FVG_IMAGES_TO_GRASP(name, object)                                                   \
  BENCHMARK_CAPTURE(ImagesToGrasp, name, std::string(object))                               \
      ->ArgNames({"ns", "lockstep"})->Args({6144, 0})->Args({6144, 1})                      \
      ->Unit(benchmark::kMillisecond)->UseRealTime()
FVG_IMAGES_TO_GRASP(mug, "025_mug/mug_visual.obj");
FVG_IMAGES_TO_GRASP(mustard_bottle, "006_mustard_bottle/mustard_bottle_visual.obj");
FVG_IMAGES_TO_GRASP(smooth_prism, "smooth-prism");

struct Input {
  std::shared_ptr<const VisualHullTest> hull;
  BoundingSphere sphere;
};

const Input& InputFor(const std::string& object) {
  static std::map<std::string, Input> cache;
  auto it = cache.find(object);
  if (it != cache.end()) return it->second;
  const Views& views = *ViewsFor(object);
  std::vector<cv::Mat> masks;
  std::vector<Eigen::Vector2d> centroids;
  std::vector<std::vector<Eigen::Vector2d>> contours;
  for (const cv::Mat& image : views.images) {
    const Silhouette sil = ExtractSilhouette(image, CenteringOptions::DefaultSilhouette());
    masks.push_back(sil.mask);
    centroids.push_back(sil.centroid);
    std::vector<Eigen::Vector2d> outer;
    for (const auto& c : sil.contours)
      if (!c.is_hole) outer.insert(outer.end(), c.points.begin(), c.points.end());
    contours.push_back(outer);
  }
  Input input;
  const Eigen::Vector3d c = TriangulateCentroidRays(views.cameras, centroids);
  input.sphere = EstimateBoundingSphere(VisualHullTest(views.cameras, masks), c, contours);
  input.hull = std::make_shared<const VisualHullTest>(views.cameras, masks, [] {
    VisualHullTestOptions o;
    o.support_plane = kTable;
    return o;
  }());
  return cache.emplace(object, std::move(input)).first->second;
}

void ModeComparison(benchmark::State& state, const std::string& object, ExecutionMode mode) {
  const Input& input = InputFor(object);
  SphereCompressionOptions compression;
  compression.ns = static_cast<int>(state.range(0));
  double to_grasp = 0, cei = 0, eegi = 0, area = 0, eps = 0, updates = 0, published = 0;
  for (auto _ : state) {
    SphereCompression recon(input.hull, input.sphere.center, input.sphere.radius, compression);
    LocalGraspPlanner planner(MakeTriFingerHand());
    SphereCompressionProducer producer(&recon);
    TimedConsumer consumer(&planner);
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
