// The two threads: lock-step is bit-identical run after run and the planner sees every snapshot;
// threaded mode finishes on the final surface; failures on either side are re-thrown, not hung.
// Silhouettes are analytic (the exact projection of a sphere), so no renderer is involved.
#include <gtest/gtest.h>

#include <atomic>
#include <tbb/global_control.h>

#include "fvg/core/error.h"
#include "fvg/grasp/planner.h"
#include "fvg/hand/hand.h"
#include "fvg/pipeline/concurrent.h"
#include "fvg/pipeline/pipeline.h"
#include "fvg/recon/center.h"
#include "fvg/recon/sphere_compression.h"
#include "fvg/sim/render_dataset.h"
#include "fvg/sim/stations.h"

namespace fvg {
namespace {

#if defined(__SANITIZE_THREAD__)
// TBB is not built with ThreadSanitizer, so its own synchronisation looks like races to it. In
// a ThreadSanitizer build (scripts/tsan.sh) the TBB loops inside the stages (the hull test's
// views, the coverage, the planner's last two hulls) run on one thread, and what is checked is
// the two threads of RunReconstructionAndPlanning and everything they share.
const tbb::global_control kSerialTbbUnderThreadSanitizer(tbb::global_control::max_allowed_parallelism, 1);
#endif

const Eigen::Vector3d kCenter(0.0, 0.0, 0.05);
constexpr double kRadius = 0.05;

// Pixels whose viewing ray passes within the radius of the centre.
cv::Mat SphereMask(const Camera& camera) {
  cv::Mat mask(camera.intrinsics.height, camera.intrinsics.width, CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < mask.rows; ++v)
    for (int u = 0; u < mask.cols; ++u) {
      const Ray ray = camera.ViewingRay(Eigen::Vector2d(u, v));
      const Eigen::Vector3d d = kCenter - ray.origin;
      const double along = d.dot(ray.direction);
      if (along > 0 && (d - along * ray.direction).norm() <= kRadius) mask.at<uchar>(v, u) = 255;
    }
  return mask;
}

struct Scene {
  std::shared_ptr<const VisualHullTest> hull;
  BoundingSphere sphere;
};

const Scene& SphereScene() {
  static const Scene scene = [] {
    Scene s;
    std::vector<Camera> cameras;
    std::vector<cv::Mat> masks;
    std::vector<std::vector<Eigen::Vector2d>> contours;
    for (const Station& station : PaperStations(StationOptions{}, kCenter)) {
      const Camera camera{DefaultIntrinsics(160, 120, 200.0), station.cam_from_world};
      cameras.push_back(camera);
      masks.push_back(SphereMask(camera));
      std::vector<Eigen::Vector2d> pts;
      for (int v = 0; v < masks.back().rows; ++v)
        for (int u = 0; u < masks.back().cols; ++u)
          if (masks.back().at<uchar>(v, u)) pts.emplace_back(u, v);
      contours.push_back(pts);
    }
    const VisualHullTest real(cameras, masks);
    s.sphere = EstimateBoundingSphere(real, kCenter, contours);
    s.hull = std::make_shared<const VisualHullTest>(cameras, masks, [] {
      VisualHullTestOptions o;
      o.support_plane = Eigen::Vector4d(0, 0, 1, 0);  // the table z = 0
      return o;
    }());
    return s;
  }();
  return scene;
}

class PlannerConsumerForTest : public SurfaceConsumer {
 public:
  explicit PlannerConsumerForTest(LocalGraspPlanner* planner) : planner_(planner) {}
  void Initialize(std::shared_ptr<const SurfaceSnapshot> s) override { planner_->Initialize(*s); }
  void Update(std::shared_ptr<const SurfaceSnapshot> s) override {
    if (!planner_->Finished()) planner_->Update(*s);
  }

 private:
  LocalGraspPlanner* planner_;
};

struct Outcome {
  ConcurrentStats stats;
  PlannerResult planner;
};

Outcome RunOnce(ExecutionMode mode) {
  const Scene& scene = SphereScene();
  SphereCompressionOptions compression;
  compression.ns = 1500;
  SphereCompression recon(scene.hull, scene.sphere.center, scene.sphere.radius, compression);
  LocalGraspPlanner planner(MakeTriFingerHand());
  SphereCompressionProducer producer(&recon);
  PlannerConsumerForTest consumer(&planner);
  ConcurrentOptions options;
  options.mode = mode;
  Outcome out;
  out.stats = RunReconstructionAndPlanning(producer, consumer, options);
  out.planner = planner.Result();
  return out;
}

TEST(Concurrent, LockStepIsBitIdenticalRunAfterRun) {
  const Outcome a = RunOnce(ExecutionMode::kLockStep);
  const Outcome b = RunOnce(ExecutionMode::kLockStep);
  ASSERT_EQ(a.planner.targets.size(), b.planner.targets.size());
  ASSERT_FALSE(a.planner.targets.empty());
  for (std::size_t i = 0; i < a.planner.targets.size(); ++i) {
    const auto& ta = a.planner.targets[i];
    const auto& tb = b.planner.targets[i];
    EXPECT_EQ(ta.snapshot_iteration, tb.snapshot_iteration) << i;
    EXPECT_EQ(ta.indices, tb.indices) << i;
    ASSERT_EQ(ta.positions.size(), tb.positions.size());
    for (std::size_t k = 0; k < ta.positions.size(); ++k) EXPECT_TRUE(ta.positions[k] == tb.positions[k]) << i;
    // Exact equality on purpose: lock-step must be bit-identical.
    EXPECT_EQ(ta.cei_deg, tb.cei_deg) << i;
    EXPECT_EQ(ta.eegi_deg, tb.eegi_deg) << i;
    EXPECT_EQ(ta.prism_area, tb.prism_area) << i;
  }
  EXPECT_EQ(a.planner.grasp.indices(), b.planner.grasp.indices());
  EXPECT_EQ(a.planner.grasp.geometry.cei_deg, b.planner.grasp.geometry.cei_deg);
  EXPECT_EQ(a.planner.status, b.planner.status);
  EXPECT_EQ(a.stats.planner_snapshot_iterations, b.stats.planner_snapshot_iterations);
}

TEST(Concurrent, LockStepPlannerSeesEverySnapshotInOrder) {
  const Outcome a = RunOnce(ExecutionMode::kLockStep);
  ASSERT_TRUE(a.stats.final_snapshot);
  EXPECT_TRUE(a.stats.final_snapshot->final);
  EXPECT_EQ(a.stats.snapshots_skipped, 0);
  EXPECT_EQ(a.stats.planner_updates, a.stats.snapshots_published);
  ASSERT_EQ(static_cast<int>(a.stats.planner_snapshot_iterations.size()), a.stats.reconstruction_iterations + 1);
  for (int i = 0; i <= a.stats.reconstruction_iterations; ++i) EXPECT_EQ(a.stats.planner_snapshot_iterations[i], i);
  EXPECT_GE(a.stats.time_to_final_grasp_ms, a.stats.reconstruction_end_ms);
}

TEST(Concurrent, ThreadedFinishesOnTheFinalSurface) {
  const Outcome t = RunOnce(ExecutionMode::kThreaded);
  ASSERT_TRUE(t.stats.final_snapshot);
  EXPECT_TRUE(t.stats.final_snapshot->final);
  ASSERT_FALSE(t.stats.planner_snapshot_iterations.empty());
  // Always newer snapshots, ending with the final one.
  for (std::size_t i = 1; i < t.stats.planner_snapshot_iterations.size(); ++i)
    EXPECT_GT(t.stats.planner_snapshot_iterations[i], t.stats.planner_snapshot_iterations[i - 1]);
  EXPECT_EQ(t.stats.planner_snapshot_iterations.back(), t.stats.reconstruction_iterations);
  EXPECT_EQ(t.stats.planner_updates + t.stats.snapshots_skipped, t.stats.snapshots_published);
  EXPECT_NE(t.planner.status, PlannerStatus::kRunning);
  EXPECT_NE(t.planner.status, PlannerStatus::kNotStarted);
  // On a sphere the initial grasp is already optimal in the paper's sense: the final indices
  // must be within the thresholds.
  EXPECT_LE(t.planner.grasp.geometry.cei_deg, 15.0);
  EXPECT_LE(t.planner.grasp.geometry.eegi_deg, 10.0);
}

TEST(Concurrent, ReconstructionIsTheSameInBothModes) {
  const Outcome t = RunOnce(ExecutionMode::kThreaded);
  const Outcome l = RunOnce(ExecutionMode::kLockStep);
  ASSERT_EQ(t.stats.final_snapshot->positions.size(), l.stats.final_snapshot->positions.size());
  EXPECT_EQ(t.stats.reconstruction_iterations, l.stats.reconstruction_iterations);
  for (std::size_t i = 0; i < t.stats.final_snapshot->positions.size(); ++i)
    ASSERT_TRUE(t.stats.final_snapshot->positions[i] == l.stats.final_snapshot->positions[i]) << i;
  // The reconstructed points lie on the analytic sphere (or on the table), to ~1 px at 0.4 m.
  int on_sphere = 0;
  for (std::size_t i = 0; i < l.stats.final_snapshot->positions.size(); ++i) {
    const Eigen::Vector3d& p = l.stats.final_snapshot->positions[i];
    if (l.stats.final_snapshot->states[i] != PointState::kFixed || p.z() < 0.01) continue;
    EXPECT_LT(std::abs((p - kCenter).norm() - kRadius), 0.006) << p.transpose();
    ++on_sphere;
  }
  EXPECT_GT(on_sphere, 1000);
}

// Fakes for the failure paths.
class CountingProducer : public SurfaceProducer {
 public:
  explicit CountingProducer(int steps, int throw_at = -1) : steps_(steps), throw_at_(throw_at) {}
  bool Done() const override { return iteration_ >= steps_; }
  void Step() override {
    ++iteration_;
    if (iteration_ == throw_at_) throw Error("reconstruction failed on purpose");
  }
  std::shared_ptr<const SurfaceSnapshot> Snapshot() const override {
    auto s = std::make_shared<SurfaceSnapshot>();
    s->iteration = iteration_;
    s->final = Done();
    return s;
  }

 private:
  int steps_, throw_at_;
  int iteration_ = 0;
};

class FakeConsumer : public SurfaceConsumer {
 public:
  explicit FakeConsumer(int throw_at = -1) : throw_at_(throw_at) {}
  void Initialize(std::shared_ptr<const SurfaceSnapshot> s) override { Update(s); }
  void Update(std::shared_ptr<const SurfaceSnapshot> s) override {
    ++calls;
    last = s->iteration;
    if (s->iteration == throw_at_) throw Error("planner failed on purpose");
  }
  int calls = 0;
  int last = -1;

 private:
  int throw_at_;
};

TEST(Concurrent, ProducerFailureIsRethrownInBothModes) {
  for (const auto mode : {ExecutionMode::kThreaded, ExecutionMode::kLockStep}) {
    CountingProducer producer(50, 3);
    FakeConsumer consumer;
    ConcurrentOptions options;
    options.mode = mode;
    try {
      RunReconstructionAndPlanning(producer, consumer, options);
      FAIL() << "no exception in " << ToString(mode);
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("reconstruction failed"), std::string::npos);
    }
  }
}

TEST(Concurrent, ConsumerFailureIsRethrownInBothModes) {
  for (const auto mode : {ExecutionMode::kThreaded, ExecutionMode::kLockStep}) {
    CountingProducer producer(50);
    FakeConsumer consumer(mode == ExecutionMode::kLockStep ? 5 : 0);
    ConcurrentOptions options;
    options.mode = mode;
    EXPECT_THROW(RunReconstructionAndPlanning(producer, consumer, options), Error) << ToString(mode);
  }
}

TEST(Concurrent, FakeLockStepCountsEveryStep) {
  CountingProducer producer(20);
  FakeConsumer consumer;
  ConcurrentOptions options;
  options.mode = ExecutionMode::kLockStep;
  const ConcurrentStats stats = RunReconstructionAndPlanning(producer, consumer, options);
  EXPECT_EQ(consumer.calls, 21);  // iterations 0..20
  EXPECT_EQ(consumer.last, 20);
  EXPECT_EQ(stats.snapshots_published, 21);
  EXPECT_EQ(stats.reconstruction_iterations, 20);
}

TEST(Concurrent, ParsesModes) {
  EXPECT_EQ(ParseExecutionMode("threaded"), ExecutionMode::kThreaded);
  EXPECT_EQ(ParseExecutionMode("lock-step"), ExecutionMode::kLockStep);
  EXPECT_THROW(ParseExecutionMode("parallel"), Error);
}

}  // namespace
}  // namespace fvg
