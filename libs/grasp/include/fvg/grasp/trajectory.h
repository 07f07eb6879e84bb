#pragma once
// Finger trajectories (SPEC stage 9): the sequence of targets gives each finger its via points;
// each via point floats at delta_f along its outward normal; a spatial low-pass filter (a
// centred moving average whose window shrinks at the ends, so the first and the final point are
// kept exactly) smooths them; then the final approach brings delta_f to zero along the final
// contact's normal.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "fvg/core/json.h"
#include "fvg/grasp/planner.h"

namespace fvg {

struct TrajectoryOptions {
  double floating_distance = 0.01;  // delta_f, metres
  int smoothing_half_window = 3;    // moving average over 2 k + 1 via points (0 = no filter)
  int approach_steps = 10;          // points of the final approach (delta_f -> 0)
  bool Check(std::string* why = nullptr) const;
};

struct FingerTrajectory {
  std::string finger;
  std::vector<Eigen::Vector3d> via_points;   // contact positions (surface), consecutive duplicates removed
  std::vector<Eigen::Vector3d> via_normals;
  std::vector<int> via_snapshot;             // snapshot iteration of each via point
  std::vector<Eigen::Vector3d> floating;     // via + delta_f * normal
  std::vector<Eigen::Vector3d> smoothed;     // low-pass filtered floating path (ends exact)
  std::vector<Eigen::Vector3d> approach;     // from the last smoothed point to the final contact
  // The whole path: smoothed then approach (ends exactly at the final contact).
  std::vector<Eigen::Vector3d> Path() const;
};

// Centred moving average with a window shrinking at the ends (first and last points unchanged).
std::vector<Eigen::Vector3d> LowPassFilter(const std::vector<Eigen::Vector3d>& points, int half_window);

std::vector<FingerTrajectory> PlanFingerTrajectories(const PlannerResult& result, const HandModel& hand,
                                                     const TrajectoryOptions& options = {});

Json TrajectoriesToJson(const std::vector<FingerTrajectory>& trajectories, const TrajectoryOptions& options);
// Writes DIR/trajectories.json, DIR/trajectories.ply (every finger) and DIR/trajectory_<finger>.ply.
void WriteTrajectories(const std::filesystem::path& dir, const std::vector<FingerTrajectory>& trajectories,
                       const TrajectoryOptions& options);

}  // namespace fvg
