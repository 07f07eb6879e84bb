#include "fvg/pipeline/concurrent.h"

#include <atomic>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>

#include "fvg/core/error.h"
#include "fvg/core/progress.h"
#include "fvg/recon/multi_center.h"
#include "fvg/recon/sphere_compression.h"

namespace fvg {

bool SphereCompressionProducer::Done() const { return compression_->Done(); }
void SphereCompressionProducer::Step() { compression_->Step(); }
std::shared_ptr<const SurfaceSnapshot> SphereCompressionProducer::Snapshot() const {
  return compression_->Snapshot();
}

bool MultiCenterCompressionProducer::Done() const { return compression_->Done(); }
void MultiCenterCompressionProducer::Step() { compression_->Step(); }
std::shared_ptr<const SurfaceSnapshot> MultiCenterCompressionProducer::Snapshot() const {
  return compression_->Snapshot();
}

std::string ToString(ExecutionMode mode) {
  return mode == ExecutionMode::kThreaded ? "threaded" : "lock-step";
}

ExecutionMode ParseExecutionMode(const std::string& text) {
  if (text == "threaded") return ExecutionMode::kThreaded;
  if (text == "lock-step" || text == "lockstep") return ExecutionMode::kLockStep;
  throw Error("unknown execution mode '" + text + "' (expected threaded or lock-step)");
}

Json ConcurrentStats::ToJson() const {
  return {{"mode", ToString(mode)},
          {"reconstruction_iterations", reconstruction_iterations},
          {"snapshots_published", snapshots_published},
          {"planner_updates", planner_updates},
          {"snapshots_skipped", snapshots_skipped},
          {"planner_snapshot_iterations", planner_snapshot_iterations},
          {"wall_ms", wall_ms},
          {"reconstruction_end_ms", reconstruction_end_ms},
          {"time_to_final_grasp_ms", time_to_final_grasp_ms},
          {"reconstruction_busy_ms", reconstruction_busy_ms},
          {"planner_busy_ms", planner_busy_ms},
          {"reconstruction_wait_ms", reconstruction_wait_ms}};
}

namespace {

// Lock-step hand-shake and the abort flag shared by the two threads.
class Gate {
 public:
  void Ack(int iteration) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      acked_ = iteration;
    }
    cv_.notify_all();
  }
  // Blocks until the planner has acknowledged `iteration` or someone aborted.
  void WaitAck(int iteration) {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait(lock, [&] { return acked_ >= iteration || aborted_; });
  }
  void Abort(std::exception_ptr error) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!error_) error_ = error;
      aborted_ = true;
    }
    cv_.notify_all();
  }
  bool aborted() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return aborted_;
  }
  std::exception_ptr error() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return error_;
  }

 private:
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  int acked_ = -1;
  bool aborted_ = false;
  std::exception_ptr error_;
};

std::shared_ptr<const SurfaceSnapshot> AsFinal(std::shared_ptr<const SurfaceSnapshot> snapshot) {
  if (!snapshot || snapshot->final) return snapshot;
  auto copy = std::make_shared<SurfaceSnapshot>(*snapshot);
  copy->final = true;
  return copy;
}

}  // namespace

ConcurrentStats RunReconstructionAndPlanning(SurfaceProducer& producer, SurfaceConsumer& consumer,
                                             const ConcurrentOptions& options) {
  const bool lock_step = options.mode == ExecutionMode::kLockStep;
  SnapshotChannel channel;
  Gate gate;
  const Stopwatch watch;

  // Each thread writes only its own statistics; they are merged after join().
  struct ReconSide {
    int published = 0;
    int final_iteration = 0;
    double end_ms = 0, busy_ms = 0, wait_ms = 0;
    std::vector<std::shared_ptr<const SurfaceSnapshot>> kept;
    std::shared_ptr<const SurfaceSnapshot> final_snapshot;
  } recon;
  struct PlannerSide {
    int updates = 0;
    std::vector<int> iterations;
    double final_ms = 0, busy_ms = 0;
  } planner;

  // The initial sphere (iteration 0) is taken before the threads start: the planner always
  // initialises on it (the paper's initial grasp on the sphere), whatever the timing.
  Stopwatch busy;
  std::shared_ptr<const SurfaceSnapshot> initial = producer.Snapshot();
  recon.busy_ms += busy.ElapsedMs();
  Require(initial != nullptr, "reconstruction produced no snapshot");
  if (producer.Done()) initial = AsFinal(initial);
  if (initial->final) recon.end_ms = watch.ElapsedMs();
  if (options.keep_snapshots) recon.kept.push_back(initial);
  recon.published = 1;
  channel.Publish(initial);
  if (options.on_published) options.on_published(*initial);

  std::thread reconstruction_thread([&] {
    std::shared_ptr<const SurfaceSnapshot> last = initial;
    try {
      std::shared_ptr<const SurfaceSnapshot> snapshot = initial;
      if (lock_step) {
        const Stopwatch wait;
        gate.WaitAck(initial->iteration);
        recon.wait_ms += wait.ElapsedMs();
      }
      while (!snapshot->final && !gate.aborted()) {
        Stopwatch step;
        producer.Step();
        snapshot = producer.Snapshot();
        // The producer's Done() is the authority on the end (e.g. a max-iterations stop).
        if (producer.Done()) snapshot = AsFinal(snapshot);
        recon.busy_ms += step.ElapsedMs();
        if (snapshot->final) recon.end_ms = watch.ElapsedMs();
        if (options.keep_snapshots) recon.kept.push_back(snapshot);
        ++recon.published;
        last = snapshot;
        channel.Publish(snapshot);
        if (options.on_published) options.on_published(*snapshot);
        if (lock_step) {
          const Stopwatch wait;
          gate.WaitAck(snapshot->iteration);
          recon.wait_ms += wait.ElapsedMs();
        }
      }
      recon.final_iteration = snapshot->iteration;
      recon.final_snapshot = snapshot;
    } catch (...) {
      gate.Abort(std::current_exception());
      // Release a planner blocked on the channel: a final snapshot that it will ignore.
      auto sentinel = std::make_shared<SurfaceSnapshot>(*last);
      sentinel->final = true;
      channel.Publish(std::move(sentinel));
    }
  });

  std::thread planner_thread([&] {
    try {
      auto process = [&](const std::shared_ptr<const SurfaceSnapshot>& snapshot, bool first) {
        const Stopwatch busy;
        if (first) {
          consumer.Initialize(snapshot);
          // A reconstruction with nothing to do: the initial surface is also the final one.
          if (snapshot->final) consumer.Update(snapshot);
        } else {
          consumer.Update(snapshot);
        }
        planner.busy_ms += busy.ElapsedMs();
        ++planner.updates;
        planner.iterations.push_back(snapshot->iteration);
        if (lock_step) gate.Ack(snapshot->iteration);
      };
      process(initial, true);
      int seen = initial->iteration;
      bool done = initial->final;
      while (!done) {
        auto snapshot = channel.WaitNewerThan(seen);
        if (gate.aborted()) break;
        process(snapshot, false);
        seen = snapshot->iteration;
        done = snapshot->final;
      }
      if (done) planner.final_ms = watch.ElapsedMs();
    } catch (...) {
      gate.Abort(std::current_exception());
    }
  });

  reconstruction_thread.join();
  planner_thread.join();
  if (auto error = gate.error()) std::rethrow_exception(error);

  ConcurrentStats stats;
  stats.mode = options.mode;
  stats.reconstruction_iterations = recon.final_iteration;
  stats.snapshots_published = recon.published;
  stats.planner_updates = planner.updates;
  stats.snapshots_skipped = recon.published - planner.updates;
  stats.planner_snapshot_iterations = std::move(planner.iterations);
  stats.wall_ms = watch.ElapsedMs();
  stats.reconstruction_end_ms = recon.end_ms;
  stats.time_to_final_grasp_ms = planner.final_ms;
  stats.reconstruction_busy_ms = recon.busy_ms;
  stats.planner_busy_ms = planner.busy_ms;
  stats.reconstruction_wait_ms = recon.wait_ms;
  stats.final_snapshot = recon.final_snapshot;
  stats.snapshots = std::move(recon.kept);
  return stats;
}

}  // namespace fvg
