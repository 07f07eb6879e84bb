#pragma once
// Finger trajectories (stage 9, the paper's order): the sequence of targets gives each finger
// its via points on the surface; a spatial low-pass filter (a centred moving average whose window
// shrinks at the ends, so the first and the final point are kept exactly) smooths them and their
// normals; the finger path floats at exactly delta_f from the filtered path along its (unit)
// filtered normals; then the final approach brings delta_f to zero along the final contact's
// normal.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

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
  std::vector<Eigen::Vector3d> via_points;        // contact positions (surface), consecutive duplicates removed
  std::vector<Eigen::Vector3d> via_normals;
  std::vector<int> via_snapshot;                  // snapshot iteration of each via point
  std::vector<Eigen::Vector3d> filtered;          // low-pass filtered via points (ends exact)
  std::vector<Eigen::Vector3d> filtered_normals;  // low-pass filtered via normals, unit
  std::vector<Eigen::Vector3d> floating;          // filtered + delta_f * filtered normal
  std::vector<Eigen::Vector3d> approach;          // from the last floating point to the final contact
  bool closes_on_surface = true;                  // false when the final contact is on a lost grid point
  // The whole path: floating then approach (ends exactly at the final contact).
  std::vector<Eigen::Vector3d> Path() const;
};

// Centred moving average with a window shrinking at the ends (first and last points unchanged).
std::vector<Eigen::Vector3d> LowPassFilter(const std::vector<Eigen::Vector3d>& points, int half_window);

std::vector<FingerTrajectory> PlanFingerTrajectories(const PlannerResult& result, const HandModel& hand,
                                                     const TrajectoryOptions& options = {});

// Writes DIR/trajectories.json, DIR/trajectories.ply (every finger) and DIR/trajectory_<finger>.ply.
void WriteTrajectories(const std::filesystem::path& dir, const std::vector<FingerTrajectory>& trajectories,
                       const TrajectoryOptions& options);

}  // namespace fvg
