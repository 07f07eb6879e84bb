#include "fvg/grasp/trajectory.h"

#include <algorithm>

#include "fvg/core/error.h"
#include "fvg/grasp/grasp_json.h"
#include "fvg/io/mesh_io.h"

namespace fvg {

bool TrajectoryOptions::Check(std::string* why) const {
  auto fail = [&](const char* m) { if (why) *why = m; return false; };
  if (!(floating_distance >= 0)) return fail("floating distance must be >= 0");
  if (smoothing_half_window < 0) return fail("smoothing half window must be >= 0");
  if (approach_steps < 1) return fail("approach steps must be >= 1");
  return true;
}

std::vector<Eigen::Vector3d> FingerTrajectory::Path() const {
  std::vector<Eigen::Vector3d> path = floating;
  for (std::size_t i = 1; i < approach.size(); ++i) path.push_back(approach[i]);
  return path;
}

std::vector<Eigen::Vector3d> LowPassFilter(const std::vector<Eigen::Vector3d>& points, int half_window) {
  const int n = static_cast<int>(points.size());
  std::vector<Eigen::Vector3d> out(points.size());
  for (int i = 0; i < n; ++i) {
    const int k = std::min({half_window, i, n - 1 - i});
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int j = i - k; j <= i + k; ++j) sum += points[j];
    out[i] = sum / (2 * k + 1);
  }
  return out;
}

std::vector<FingerTrajectory> PlanFingerTrajectories(const PlannerResult& result, const HandModel& hand,
                                                     const TrajectoryOptions& options) {
  std::string why;
  Require(options.Check(&why), "trajectories: ", why);
  std::vector<FingerTrajectory> trajectories;
  const int fingers = static_cast<int>(result.grasp.contacts.size());
  for (int f = 0; f < fingers; ++f) {
    FingerTrajectory t;
    t.finger = f < hand.finger_count() ? hand.fingers[f].name : "finger_" + std::to_string(f);
    for (const auto& record : result.targets) {
      if (static_cast<int>(record.positions.size()) <= f) continue;
      const Eigen::Vector3d& p = record.positions[f];
      if (!t.via_points.empty() && (t.via_points.back() - p).norm() < 1e-9) continue;
      t.via_points.push_back(p);
      t.via_normals.push_back(record.normals[f]);
      t.via_snapshot.push_back(record.snapshot_iteration);
    }
    // The final point is the reported grasp's contact (on the newest surface the planner had).
    const auto& final_contact = result.grasp.contacts[f];
    t.closes_on_surface = !final_contact.lost;
    if (t.via_points.empty() || (t.via_points.back() - final_contact.position).norm() > 1e-9) {
      t.via_points.push_back(final_contact.position);
      t.via_normals.push_back(final_contact.normal);
      t.via_snapshot.push_back(result.grasp.snapshot_iteration);
    }
    // Filter first, then float at delta_f along the filtered (renormalised) normals.
    t.filtered = LowPassFilter(t.via_points, options.smoothing_half_window);
    t.filtered_normals = LowPassFilter(t.via_normals, options.smoothing_half_window);
    for (std::size_t i = 0; i < t.filtered.size(); ++i) {
      Eigen::Vector3d& normal = t.filtered_normals[i];
      // Opposite normals averaging to nothing: keep the via point's own.
      normal = normal.norm() > 1e-9 ? Eigen::Vector3d(normal.normalized()) : Eigen::Vector3d(t.via_normals[i].normalized());
      t.floating.push_back(t.filtered[i] + options.floating_distance * normal);
    }
    const Eigen::Vector3d start = t.floating.back();
    for (int s = 0; s <= options.approach_steps; ++s) {
      const double remaining = 1.0 - static_cast<double>(s) / options.approach_steps;
      t.approach.push_back(s == options.approach_steps ? final_contact.position
                                                       : final_contact.position + remaining * (start - final_contact.position));
    }
    trajectories.push_back(std::move(t));
  }
  return trajectories;
}

void WriteTrajectories(const std::filesystem::path& dir, const std::vector<FingerTrajectory>& trajectories,
                       const TrajectoryOptions& options) {
  WriteJsonFile(dir / "trajectories.json", TrajectoriesToJson(trajectories, options));
  std::vector<std::vector<Eigen::Vector3d>> all;
  for (const auto& t : trajectories) {
    all.push_back(t.Path());
    WritePolylinesPly(dir / ("trajectory_" + t.finger + ".ply"), {t.Path()});
  }
  WritePolylinesPly(dir / "trajectories.ply", all);
}

}  // namespace fvg
