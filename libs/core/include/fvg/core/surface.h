#pragma once
// The sampled surface that reconstruction publishes after every iteration and the planner
// reads (stages 5, 8, 10). A snapshot is immutable once published and shared by pointer,
// so the planner never copies it and the reconstruction never waits for the planner.
#include <Eigen/Core>
#include <array>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

namespace fvg {

enum class PointState : std::uint8_t {
  kMoving = 0,   // still travelling toward the centre
  kEntered = 1,  // entered the hull once, backed off, continues with a finer step
  kFixed = 2,    // on the surface (second entry / converged)
  kLost = 3,     // reached the centre without entering (centre outside the object)
};

// Grid topology of a reconstruction: the unit direction of each sample from its centre and its
// ring of (up to) 8 neighbours; -1 pads rings of 7 at the grid's singular points. A surface
// merged from several centres (non-star-shaped hulls, fvg/recon/multi_center.h) is the union of
// `grid_count` cube-sphere grids, block b holding indices b * 6 N^2 ... (b + 1) * 6 N^2 - 1 with
// directions from centre b; its final topology also links points across the seams between
// blocks.
struct SurfaceTopology {
  std::vector<Eigen::Vector3d> directions;
  std::vector<std::array<int, 8>> neighbors;
  int grid_resolution = 0;  // points per cube-face edge (cube-sphere grid), 0 when not a grid
  int grid_count = 1;       // cube-sphere grids (one per centre) in this topology
  std::size_t size() const { return directions.size(); }
};

struct SurfaceSnapshot {
  int iteration = 0;
  bool final = false;  // reconstruction has ended: every point is fixed or lost
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // the (main) centre
  // One per grid block when the topology has several (centers[0] == center); may be empty
  // for a single grid.
  std::vector<Eigen::Vector3d> centers;
  std::shared_ptr<const SurfaceTopology> topology;
  std::vector<Eigen::Vector3d> positions;  // one per grid point (lost points: at their centre)
  std::vector<PointState> states;
  std::vector<Eigen::Vector3d> normals;    // optional: outward unit normals, empty if not computed
};

// Latest-wins mailbox between the reconstruction thread (Publish) and the planner (Latest /
// WaitNewerThan). Thread-safe.
class SnapshotChannel {
 public:
  void Publish(std::shared_ptr<const SurfaceSnapshot> snapshot) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      latest_ = std::move(snapshot);
    }
    cv_.notify_all();
  }
  std::shared_ptr<const SurfaceSnapshot> Latest() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return latest_;
  }
  // Blocks until a snapshot with iteration > `iteration` (or a final one) is published.
  std::shared_ptr<const SurfaceSnapshot> WaitNewerThan(int iteration) const {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait(lock, [&] { return latest_ && (latest_->iteration > iteration || latest_->final); });
    return latest_;
  }

 private:
  mutable std::mutex mutex_;
  mutable std::condition_variable cv_;
  std::shared_ptr<const SurfaceSnapshot> latest_;
};

}  // namespace fvg
