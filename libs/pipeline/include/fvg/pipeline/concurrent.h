#pragma once
// The paper's two synchronised processes (stage 10): reconstruction and grasp planning on
// two threads, connected by a latest-wins SnapshotChannel (fvg/core/surface.h).
//
//  - kThreaded: the reconstruction thread steps as fast as it can and publishes a snapshot after
//    every iteration; the planner thread always takes the newest snapshot (skipping the ones it
//    had no time for) and finishes on the final surface. Fast, not reproducible: which
//    snapshots the planner sees depends on timing.
//  - kLockStep: the same two threads, but the reconstruction waits after each publication until
//    the planner has finished with that snapshot (the paper's "planner between two
//    reconstruction steps"). The planner sees every snapshot, in order: bit-identical results
//    run after run.
//
// Snapshots are immutable and shared by pointer: the threads share nothing else, so neither mode
// has data races (scripts/tsan.sh checks it with ThreadSanitizer).
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "fvg/core/json.h"
#include "fvg/core/surface.h"
#include "fvg/core/surface_producer.h"

namespace fvg {

class SphereCompression;
class MultiCenterCompression;

// The reconstruction side is a SurfaceProducer (fvg/core/surface_producer.h): one iteration per Step(), a
// snapshot of the current state.

// The planner side: Initialize with the first snapshot (always the initial sphere, taken before
// the threads start), then Update with newer ones; the last one has final = true. When the
// first snapshot is already final, Initialize and Update both get it.
class SurfaceConsumer {
 public:
  virtual ~SurfaceConsumer() = default;
  virtual void Initialize(std::shared_ptr<const SurfaceSnapshot> snapshot) = 0;
  virtual void Update(std::shared_ptr<const SurfaceSnapshot> snapshot) = 0;
};

// Adapts fvg::SphereCompression (fvg/recon/sphere_compression.h) to SurfaceProducer.
class SphereCompressionProducer : public SurfaceProducer {
 public:
  explicit SphereCompressionProducer(SphereCompression* compression) : compression_(compression) {}
  bool Done() const override;
  void Step() override;
  std::shared_ptr<const SurfaceSnapshot> Snapshot() const override;

 private:
  SphereCompression* compression_;
};

// Adapts fvg::MultiCenterCompression (fvg/recon/multi_center.h) to SurfaceProducer.
class MultiCenterCompressionProducer : public SurfaceProducer {
 public:
  explicit MultiCenterCompressionProducer(MultiCenterCompression* compression) : compression_(compression) {}
  bool Done() const override;
  void Step() override;
  std::shared_ptr<const SurfaceSnapshot> Snapshot() const override;

 private:
  MultiCenterCompression* compression_;
};

enum class ExecutionMode { kThreaded, kLockStep };
std::string ToString(ExecutionMode mode);  // "threaded" | "lock-step"
// "threaded" | "lock-step" (also "lockstep"); throws fvg::Error otherwise.
ExecutionMode ParseExecutionMode(const std::string& text);

struct ConcurrentOptions {
  ExecutionMode mode = ExecutionMode::kThreaded;
  bool keep_snapshots = true;  // keep every published snapshot (figures of the steps)
  // Called on the reconstruction thread after each publication (progress); keep it cheap.
  std::function<void(const SurfaceSnapshot&)> on_published;
};

struct ConcurrentStats {
  ExecutionMode mode = ExecutionMode::kThreaded;
  int reconstruction_iterations = 0;  // iteration of the final snapshot
  int snapshots_published = 0;
  int planner_updates = 0;            // Initialize + Update calls
  int snapshots_skipped = 0;          // published but never seen by the planner
  std::vector<int> planner_snapshot_iterations;  // the snapshot iteration of each planner call
  double wall_ms = 0.0;               // start to both threads done
  double reconstruction_end_ms = 0.0; // start to the final snapshot's publication
  double time_to_final_grasp_ms = 0.0;  // start to the planner done with the final snapshot
  double reconstruction_busy_ms = 0.0;  // inside Step() + Snapshot()
  double planner_busy_ms = 0.0;         // inside Initialize() + Update()
  double reconstruction_wait_ms = 0.0;  // lock-step: reconstruction waiting for the planner
  std::shared_ptr<const SurfaceSnapshot> final_snapshot;
  std::vector<std::shared_ptr<const SurfaceSnapshot>> snapshots;  // when keep_snapshots

  Json ToJson() const;  // everything but the snapshots
};

// Runs both sides to the end on two threads. Exceptions thrown by either side are re-thrown here
// (the first one) after both threads have stopped; the other side is released so it cannot hang.
ConcurrentStats RunReconstructionAndPlanning(SurfaceProducer& producer, SurfaceConsumer& consumer,
                                             const ConcurrentOptions& options = {});

}  // namespace fvg
