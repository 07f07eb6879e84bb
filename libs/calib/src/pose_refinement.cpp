#include "fvg/calib/pose_refinement.h"

#include <Eigen/Dense>
#include <algorithm>
#include <numbers>
#include <cmath>
#include <cstdlib>
#include <numeric>
#include <optional>
#include <random>
#include <sstream>

#include "fvg/core/error.h"
#include "fvg/core/progress.h"
#include "parallel.h"

namespace fvg {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

std::string Fixed(double value, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << value;
  return s.str();
}

double Rms(const std::vector<double>& values) {
  if (values.empty()) return 0.0;
  double sum = 0.0;
  for (const double v : values) sum += v * v;
  return std::sqrt(sum / static_cast<double>(values.size()));
}

std::vector<double> Quantiles(std::vector<double> values) {
  std::vector<double> out;
  if (values.empty()) return out;
  std::sort(values.begin(), values.end());
  for (const double q : {0.5, 0.9, 0.99}) {
    out.push_back(values[std::min(values.size() - 1, static_cast<std::size_t>(q * values.size()))]);
  }
  return out;
}

struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, normal.z() > 0
  double offset = 0.0;                                // normal . x + offset = 0
  double Distance(const Eigen::Vector3d& x) const { return normal.dot(x) + offset; }
  double TiltDeg() const { return std::acos(std::clamp(normal.z(), -1.0, 1.0)) * kRadToDeg; }
  double HeightAtOrigin() const { return -offset / normal.z(); }  // plane z on the world z axis
};

Plane FitPlaneLeastSquares(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : points) centroid += p;
  centroid /= static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& p : points) scatter += (p - centroid) * (p - centroid).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  Plane plane;
  plane.normal = eig.eigenvectors().col(0);
  if (plane.normal.z() < 0) plane.normal = -plane.normal;
  plane.offset = -plane.normal.dot(centroid);
  return plane;
}

// RANSAC for the table among candidate points: the plane (tilt below max_tilt) with most
// inliers, refitted by least squares. Returns the inlier indices into `points`.
std::vector<int> FindTablePlane(const std::vector<Eigen::Vector3d>& points, double inlier_m,
                                double max_tilt_deg, Plane* plane_out) {
  std::vector<int> best;
  if (points.size() < 3) return best;
  std::mt19937 rng(12345);  // deterministic: the same input gives the same table
  std::uniform_int_distribution<std::size_t> pick(0, points.size() - 1);
  const double cos_max_tilt = std::cos(max_tilt_deg * std::numbers::pi / 180.0);
  Plane best_plane;
  for (int iteration = 0; iteration < 500; ++iteration) {
    const auto& a = points[pick(rng)];
    const auto& b = points[pick(rng)];
    const auto& c = points[pick(rng)];
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-12) continue;
    n.normalize();
    if (n.z() < 0) n = -n;
    if (n.z() < cos_max_tilt) continue;
    Plane plane{n, -n.dot(a)};
    std::vector<int> inliers;
    for (std::size_t k = 0; k < points.size(); ++k) {
      if (std::abs(plane.Distance(points[k])) <= inlier_m) inliers.push_back(static_cast<int>(k));
    }
    if (inliers.size() > best.size()) {
      best = std::move(inliers);
      best_plane = plane;
    }
  }
  if (best.size() < 3) return {};
  // Two rounds of least-squares refit and re-selection.
  for (int round = 0; round < 2; ++round) {
    std::vector<Eigen::Vector3d> inlier_points;
    for (const int k : best) inlier_points.push_back(points[k]);
    const Plane refit = FitPlaneLeastSquares(inlier_points);
    if (refit.normal.z() < cos_max_tilt) break;
    best_plane = refit;
    best.clear();
    for (std::size_t k = 0; k < points.size(); ++k) {
      if (std::abs(best_plane.Distance(points[k])) <= inlier_m) best.push_back(static_cast<int>(k));
    }
  }
  *plane_out = best_plane;
  return best;
}

void ValidateCameras(const std::vector<Camera>& cameras) {
  Require(!cameras.empty(), "pose refinement: no cameras");
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    std::string why;
    Require(cameras[i].intrinsics.IsValid(&why),
            "pose refinement: view " + std::to_string(i) + ": invalid camera: ", why);
    Require(cameras[i].cam_from_world.IsValid(&why),
            "pose refinement: view " + std::to_string(i) + ": invalid given pose: ", why);
  }
}

// Keeps the observations for which keep(k, error_k) holds, then drops points left with < 2
// observations. `point_track` follows the points, `observation_source` (each observation's
// index in its track) the observations.
template <typename Keep>
void FilterObservations(const Keep& keep, BundleProblem* problem, std::vector<int>* point_track,
                        std::vector<int>* observation_source) {
  const std::vector<double> errors = ReprojectionErrors(*problem);
  std::vector<int> count(problem->points.size(), 0);
  std::vector<std::size_t> kept;
  for (std::size_t k = 0; k < errors.size(); ++k) {
    if (keep(k, errors[k])) {
      kept.push_back(k);
      ++count[problem->observations[k].point];
    }
  }
  std::vector<int> new_index(problem->points.size(), -1);
  std::vector<Eigen::Vector3d> points;
  std::vector<bool> on_table;
  std::vector<int> tracks;
  for (std::size_t j = 0; j < problem->points.size(); ++j) {
    if (count[j] < 2) continue;
    new_index[j] = static_cast<int>(points.size());
    points.push_back(problem->points[j]);
    on_table.push_back(!problem->on_table.empty() && problem->on_table[j]);
    tracks.push_back((*point_track)[j]);
  }
  std::vector<BundleObservation> observations;
  std::vector<int> sources;
  for (const std::size_t k : kept) {
    BundleObservation obs = problem->observations[k];
    if (new_index[obs.point] < 0) continue;
    obs.point = new_index[obs.point];
    observations.push_back(obs);
    sources.push_back((*observation_source)[k]);
  }
  problem->points = std::move(points);
  problem->on_table = std::move(on_table);
  problem->observations = std::move(observations);
  *point_track = std::move(tracks);
  *observation_source = std::move(sources);
}

// Connected components of the views, joined by the points they observe together (held views
// are their own components). Returns a component index per view.
std::vector<int> ViewComponents(const BundleProblem& problem) {
  const std::size_t n = problem.cameras.size();
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::vector<int> first_view(problem.points.size(), -1);
  for (const BundleObservation& obs : problem.observations) {
    if (!problem.camera_fixed.empty() && problem.camera_fixed[obs.view]) continue;
    int& first = first_view[obs.point];
    if (first < 0) {
      first = obs.view;
    } else {
      parent[find(obs.view)] = find(first);
    }
  }
  std::vector<int> component(n);
  for (std::size_t i = 0; i < n; ++i) component[i] = find(static_cast<int>(i));
  return component;
}

std::vector<int> ObservationsPerView(const BundleProblem& problem) {
  std::vector<int> count(problem.cameras.size(), 0);
  for (const auto& obs : problem.observations) ++count[obs.view];
  return count;
}

}  // namespace

std::string PoseRefinementStatusName(PoseRefinementStatus status) {
  switch (status) {
    case PoseRefinementStatus::kRefined: return "refined";
    case PoseRefinementStatus::kKeptAlreadyConsistent: return "kept_input_already_consistent";
    case PoseRefinementStatus::kKeptTooFewFeatures: return "kept_input_too_few_features";
    case PoseRefinementStatus::kKeptSolverFailed: return "kept_input_solver_failed";
  }
  return "?";
}

std::string ViewStatusName(ViewStatus status) {
  switch (status) {
    case ViewStatus::kRefined: return "refined";
    case ViewStatus::kHeldTooFewObservations: return "held_too_few_observations";
    case ViewStatus::kHeldNotObservable: return "held_not_observable";
  }
  return "?";
}

bool PoseRefinementOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  std::string sub;
  if (!features.Check(&sub)) return fail("features: " + sub);
  if (!matching.Check(&sub)) return fail("matching: " + sub);
  if (!keypoint_refinement.Check(&sub)) return fail(sub);
  if (!bundle.Check(&sub)) return fail("bundle: " + sub);
  if (min_tracks < 1) return fail("min_tracks must be >= 1");
  if (min_observations_per_view < 1) return fail("min_observations_per_view must be >= 1");
  if (!(outlier_threshold_px > 0)) return fail("outlier_threshold_px must be > 0");
  if (!(initial_outlier_threshold_px > 0)) return fail("initial_outlier_threshold_px must be > 0");
  if (!(outlier_sigmas > 0)) return fail("outlier_sigmas must be > 0");
  if (rounds < 1) return fail("rounds must be >= 1");
  if (round_max_iterations < 1) return fail("round_max_iterations must be >= 1");
  if (!(table_search_m > 0)) return fail("table_search_m must be > 0");
  if (!(max_table_tilt_deg > 0 && max_table_tilt_deg < 90)) return fail("max_table_tilt_deg must be in (0, 90)");
  if (!(table_inlier_m > 0)) return fail("table_inlier_m must be > 0");
  if (min_table_points < 3) return fail("min_table_points must be >= 3");
  if (!(mask_margin_px >= 0)) return fail("mask_margin_px must be >= 0");
  if (!(min_rms_improvement >= 0 && min_rms_improvement < 1)) return fail("min_rms_improvement must be in [0, 1)");
  if (!(max_rotation_change_deg > 0)) return fail("max_rotation_change_deg must be > 0");
  if (!(max_center_change_m > 0)) return fail("max_center_change_m must be > 0");
  if (!(max_prior_share > 0 && max_prior_share <= 1)) return fail("max_prior_share must be in (0, 1]");
  if (num_threads < 0 || num_threads > 4096) return fail("num_threads must be in 0..4096 (0: all cores)");
  if (!(triangulation.max_reprojection_error_px > 0)) return fail("triangulation: max_reprojection_error_px must be > 0");
  return true;
}

PoseRefinementResult RefinePosesFromTracks(const std::vector<Camera>& given_cameras,
                                           const std::vector<Track>& tracks,
                                           const PoseRefinementOptions& options,
                                           const KeypointRelocation& relocate) {
  const Stopwatch watch;
  std::string why;
  Require(options.Check(&why), "pose refinement options: ", why);
  ValidateCameras(given_cameras);
  const std::size_t num_views = given_cameras.size();
  for (std::size_t t = 0; t < tracks.size(); ++t) {
    for (const auto& obs : tracks[t].observations) {
      Require(obs.view >= 0 && obs.view < static_cast<int>(num_views),
              "pose refinement: track " + std::to_string(t) + " observes view " +
                  std::to_string(obs.view) + ", but there are " + std::to_string(num_views) + " views");
      Require(obs.pixel.allFinite(), "pose refinement: track " + std::to_string(t) + " has a non-finite pixel");
    }
  }
  BundleOptions bundle = options.bundle;
  bundle.num_threads = options.num_threads;
  BundleOptions round_bundle = bundle;
  round_bundle.max_iterations = std::min(bundle.max_iterations, options.round_max_iterations);
  round_bundle.function_tolerance = std::max(bundle.function_tolerance, 1e-6);

  PoseRefinementResult result;
  PoseRefinementSummary& summary = result.summary;
  summary.views.resize(num_views);
  summary.tracks = static_cast<int>(tracks.size());
  for (const Camera& c : given_cameras) result.cam_from_world.push_back(c.cam_from_world);
  auto keep_input = [&](PoseRefinementStatus status, const std::string& message) {
    summary.status = status;
    summary.message = message;
    for (std::size_t i = 0; i < num_views; ++i) result.cam_from_world[i] = given_cameras[i].cam_from_world;
    summary.time_ms = watch.ElapsedMs();
    return result;
  };

  // Triangulate with the given poses (generous error bound: they are wrong by design).
  std::vector<Track> working = tracks;  // observations re-located in place
  BundleProblem problem;
  problem.cameras = given_cameras;
  for (const Camera& c : given_cameras) problem.prior_cam_from_world.push_back(c.cam_from_world);
  std::vector<int> point_track;         // track index of each point
  std::vector<int> observation_source;  // index of each observation in its track
  {
    const Stopwatch triangulation_watch;
    std::vector<std::optional<TriangulatedPoint>> triangulated(tracks.size());
    calib_internal::ParallelFor(tracks.size(), options.num_threads, [&](std::size_t t) {
      triangulated[t] = TriangulateTrack(tracks[t], given_cameras, options.triangulation);
    });
    for (std::size_t t = 0; t < tracks.size(); ++t) {
      if (!triangulated[t]) continue;
      const int index = static_cast<int>(problem.points.size());
      problem.points.push_back(triangulated[t]->point);
      point_track.push_back(static_cast<int>(t));
      for (std::size_t k = 0; k < tracks[t].observations.size(); ++k) {
        problem.observations.push_back({tracks[t].observations[k].view, index, tracks[t].observations[k].pixel});
        observation_source.push_back(static_cast<int>(k));
      }
    }
    summary.stages.triangulation_ms = triangulation_watch.ElapsedMs();
  }
  problem.on_table.assign(problem.points.size(), false);
  summary.tracks_triangulated = static_cast<int>(problem.points.size());

  // Views held at their given pose: too few observations, or not observable (below). A held
  // view takes no part: its observations are dropped.
  std::vector<bool> not_observable(num_views, false);
  std::vector<PoseUncertainty> held_uncertainty(num_views);
  std::vector<std::string> held_note(num_views);
  auto update_fixed = [&]() {
    const std::vector<int> count = ObservationsPerView(problem);
    problem.camera_fixed.assign(num_views, false);
    int refinable = 0;
    for (std::size_t i = 0; i < num_views; ++i) {
      problem.camera_fixed[i] = not_observable[i] || count[i] < options.min_observations_per_view;
      if (!problem.camera_fixed[i]) ++refinable;
    }
    return refinable;
  };
  auto drop_held_views = [&]() {
    update_fixed();
    FilterObservations([&](std::size_t k, double) { return !problem.camera_fixed[problem.observations[k].view]; },
                       &problem, &point_track, &observation_source);
    return update_fixed();
  };

  auto too_few = [&](const std::string& when) {
    return keep_input(PoseRefinementStatus::kKeptTooFewFeatures,
                      "too few features to refine the poses (" + when + ": " +
                          std::to_string(problem.points.size()) + " usable tracks, at least " +
                          std::to_string(options.min_tracks) + " needed, views with >= " +
                          std::to_string(options.min_observations_per_view) +
                          " observations: " + std::to_string(update_fixed()) +
                          "); the input poses are kept unchanged");
  };
  if (static_cast<int>(problem.points.size()) < options.min_tracks || update_fixed() < 2) {
    return too_few("after triangulation");
  }
  drop_held_views();

  bool have_masks = false;
  for (const Track& t : tracks) have_masks = have_masks || t.label != TrackLabel::kUnknown;
  const Stopwatch bundle_watch;
  double relocation_ms = 0.0;
  Progress progress("pose refinement: bundle adjustment", static_cast<std::size_t>(options.rounds) + 1, options.progress,
                    "solves");
  // Each solve also reports its solver iterations (a solve of 50 views takes seconds).
  auto solve_with_progress = [&](const BundleOptions& solve_options, const std::string& name) {
    Progress iterations("pose refinement: bundle adjustment, " + name, 0, options.progress, "iterations");
    iterations.SetFirstLineAfter(1.0);  // most solves take a fraction of a second
    BundleOptions with_progress = solve_options;
    with_progress.progress = &iterations;
    return BundleAdjust(with_progress, &problem);
  };
  for (int round = 0; round < options.rounds; ++round) {
    if (round == 1 && options.use_table_plane) {
      // Table: candidates off the object near z = 0, then a RANSAC plane among them.
      std::vector<Eigen::Vector3d> candidates;
      std::vector<int> candidate_point;
      for (std::size_t j = 0; j < problem.points.size(); ++j) {
        // With masks, only tracks seen off the object in every view; without, any track.
        const TrackLabel label = tracks[point_track[j]].label;
        if (have_masks ? label != TrackLabel::kBackground : label == TrackLabel::kObject) continue;
        if (std::abs(problem.points[j].z()) > options.table_search_m) continue;
        candidates.push_back(problem.points[j]);
        candidate_point.push_back(static_cast<int>(j));
      }
      Plane plane;
      const std::vector<int> inliers =
          FindTablePlane(candidates, options.table_inlier_m, options.max_table_tilt_deg, &plane);
      if (static_cast<int>(inliers.size()) >= options.min_table_points) {
        summary.table_constraint_used = true;
        summary.table_tilt_before_deg = plane.TiltDeg();
        summary.table_height_before_m = plane.HeightAtOrigin();
        // The minimal rigid motion that lays the fitted plane onto z = 0 (no yaw, no x/y
        // shift of the origin's vertical): a good start for the constrained rounds.
        const Eigen::Matrix3d rotation =
            Eigen::Quaterniond::FromTwoVectors(plane.normal, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        const Eigen::Vector3d on_plane(0, 0, plane.HeightAtOrigin());
        const Rigid3d new_from_old(Eigen::Quaterniond(rotation),
                                   -(rotation * on_plane).z() * Eigen::Vector3d::UnitZ());
        const Rigid3d old_from_new = new_from_old.Inverse();
        for (std::size_t i = 0; i < num_views; ++i) {
          if (!problem.camera_fixed[i]) problem.cameras[i].cam_from_world = problem.cameras[i].cam_from_world * old_from_new;
        }
        for (Eigen::Vector3d& x : problem.points) x = new_from_old * x;
        for (const int k : inliers) {
          const int j = candidate_point[k];
          problem.on_table[j] = true;
          problem.points[j].z() = 0.0;
        }
        summary.table_points = static_cast<int>(inliers.size());
      }
    }
    const BundleSummary solve =
        solve_with_progress(round_bundle, "round " + std::to_string(round + 1) + "/" + std::to_string(options.rounds));
    progress.Add();
    summary.rounds.push_back(solve);
    summary.final_solve = solve;
    if (!solve.solved) {
      summary.stages.bundle_ms = bundle_watch.ElapsedMs() - relocation_ms;
      return keep_input(PoseRefinementStatus::kKeptSolverFailed,
                        "the bundle adjustment failed (" + solve.termination + ": " + solve.message +
                            "); the input poses are kept unchanged");
    }
    double threshold = std::max(options.initial_outlier_threshold_px, options.outlier_threshold_px);
    if (round > 0) {
      std::vector<double> errors = ReprojectionErrors(problem);
      std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
      const double sigma = errors.empty() ? 0.0 : errors[errors.size() / 2] / 1.1774;
      threshold = std::max(options.outlier_threshold_px, options.outlier_sigmas * sigma);
    }
    summary.outlier_thresholds_px.push_back(threshold);
    FilterObservations([&](std::size_t, double error) { return error <= threshold; }, &problem, &point_track,
                       &observation_source);
    if (static_cast<int>(problem.points.size()) < options.min_tracks || update_fixed() < 2) {
      summary.stages.bundle_ms = bundle_watch.ElapsedMs() - relocation_ms;
      return too_few("after outlier removal in round " + std::to_string(round + 1));
    }
    drop_held_views();
    if (round == 0 && relocate) {
      // Re-locate the observations that survived the first round (the others are outliers or
      // untriangulable: not worth the alignment), then continue with them.
      const Stopwatch relocation_watch;
      std::vector<Track> survivors(problem.points.size());
      std::vector<std::vector<std::size_t>> survivor_observation(problem.points.size());
      for (std::size_t k = 0; k < problem.observations.size(); ++k) {
        const int j = problem.observations[k].point;
        survivors[j].observations.push_back(working[point_track[j]].observations[observation_source[k]]);
        survivor_observation[j].push_back(k);
      }
      summary.keypoint_refinement = relocate(&survivors);
      for (std::size_t j = 0; j < survivors.size(); ++j) {
        for (std::size_t m = 0; m < survivors[j].observations.size(); ++m) {
          const std::size_t k = survivor_observation[j][m];
          problem.observations[k].pixel = survivors[j].observations[m].pixel;
          working[point_track[j]].observations[observation_source[k]].pixel = survivors[j].observations[m].pixel;
        }
      }
      relocation_ms = relocation_watch.ElapsedMs();
      summary.stages.relocation_ms = relocation_ms;
      progress.Exclude(relocation_ms / 1000.0);
    }
  }
  // The last removal may have changed the problem slightly: one final solve on what is kept,
  // with the poses' uncertainty. A view the images do not determine is held at its given pose
  // and the problem solved again without it.
  bundle.compute_uncertainty = true;
  for (int pass = 0;; ++pass) {
    // Views that share no track with the largest group of views float freely against it.
    {
      const std::vector<int> component = ViewComponents(problem);
      std::vector<int> size(num_views, 0);
      for (std::size_t i = 0; i < num_views; ++i) {
        if (!problem.camera_fixed[i]) ++size[component[i]];
      }
      const int main = static_cast<int>(std::max_element(size.begin(), size.end()) - size.begin());
      bool dropped = false;
      for (std::size_t i = 0; i < num_views; ++i) {
        if (problem.camera_fixed[i] || component[i] == main) continue;
        not_observable[i] = true;
        held_note[i] = "shares no track with the main group of views";
        problem.cameras[i].cam_from_world = problem.prior_cam_from_world[i];
        dropped = true;
      }
      if (dropped && (drop_held_views() < 2 || static_cast<int>(problem.points.size()) < options.min_tracks)) {
        return too_few("after holding the views that share no track with the others");
      }
    }
    // A view held after a final solve costs one more solve than planned.
    if (pass > 0) progress.SetTotal(static_cast<std::size_t>(options.rounds) + 1 + pass);
    const BundleSummary solve = solve_with_progress(bundle, pass == 0 ? "final solve" : "final solve " + std::to_string(pass + 1));
    progress.Add();
    summary.rounds.push_back(solve);
    summary.final_solve = solve;
    summary.stages.uncertainty_ms += solve.uncertainty_ms;
    if (!solve.solved) {
      return keep_input(PoseRefinementStatus::kKeptSolverFailed,
                        "the final bundle adjustment failed (" + solve.termination + ")");
    }
    bool changed = false;
    for (std::size_t i = 0; i < num_views; ++i) {
      const PoseUncertainty& u = problem.uncertainty[i];
      if (problem.camera_fixed[i] || !u.computed || u.prior_share <= options.max_prior_share) continue;
      not_observable[i] = true;
      held_uncertainty[i] = u;
      held_note[i] = "given the other poses the images leave " + Fixed(100 * u.prior_share, 0) +
                     "% of its prior variance in one direction (limit " + Fixed(100 * options.max_prior_share, 0) + "%)";
      problem.cameras[i].cam_from_world = problem.prior_cam_from_world[i];
      changed = true;
    }
    if (!changed || pass >= 2) break;
    if (drop_held_views() < 2 || static_cast<int>(problem.points.size()) < options.min_tracks) {
      return too_few("after holding the views the images do not determine");
    }
  }
  progress.Done();
  summary.stages.bundle_ms = bundle_watch.ElapsedMs() - relocation_ms - summary.stages.uncertainty_ms;
  summary.observations = static_cast<int>(problem.observations.size());
  summary.hand_eye_estimated = options.bundle.estimate_hand_eye;
  summary.hand_eye = problem.hand_eye;
  if (!summary.table_constraint_used) summary.table_points = 0;

  // "Before": the same observations and model with the given poses, points re-fitted.
  const Stopwatch acceptance_watch;
  BundleProblem before = problem;
  before.cameras = given_cameras;
  calib_internal::ParallelFor(before.points.size(), options.num_threads, [&](std::size_t j) {
    const auto x = TriangulateTrack(working[point_track[j]], given_cameras,
                                    TriangulationOptions{0.0, 1e9, options.triangulation.gauss_newton_iterations});
    if (x) before.points[j] = x->point;
    if (before.on_table[j]) before.points[j].z() = 0.0;
  });
  // A point may sit behind a given camera only in pathological cases; such points keep
  // the refined estimate (their errors then count against the given poses).
  for (std::size_t k = 0; k < before.observations.size(); ++k) {
    const auto& obs = before.observations[k];
    Eigen::Vector3d x = before.points[obs.point];
    if (before.on_table[obs.point]) x.z() = 0;
    if (!(before.cameras[obs.view].Depth(x) > 1e-6)) before.points[obs.point] = problem.points[obs.point];
  }
  BundleOptions structure_only = bundle;
  structure_only.refine_poses = false;
  structure_only.compute_uncertainty = false;
  BundleProblem before_free = before;
  std::fill(before_free.on_table.begin(), before_free.on_table.end(), false);
  try {
    BundleAdjust(structure_only, &before);
    BundleAdjust(structure_only, &before_free);
  } catch (const Error&) {
    // A point behind a given camera: leave the before-points as triangulated.
  }
  const std::vector<double> errors_before = ReprojectionErrors(before);
  const std::vector<double> errors_after = ReprojectionErrors(problem);
  summary.rms_before_px = Rms(errors_before);
  summary.rms_after_px = Rms(errors_after);
  summary.rms_before_unconstrained_px = Rms(ReprojectionErrors(before_free));
  summary.error_quantiles_before_px = Quantiles(errors_before);
  summary.error_quantiles_after_px = Quantiles(errors_after);
  summary.stages.acceptance_ms = acceptance_watch.ElapsedMs();
  {
    std::vector<std::vector<double>> per_view_before(num_views), per_view_after(num_views);
    for (std::size_t k = 0; k < problem.observations.size(); ++k) {
      per_view_before[problem.observations[k].view].push_back(errors_before[k]);
      per_view_after[problem.observations[k].view].push_back(errors_after[k]);
    }
    for (std::size_t i = 0; i < num_views; ++i) {
      ViewRefinementStats& v = summary.views[i];
      v.observations = static_cast<int>(per_view_after[i].size());
      v.status = not_observable[i]         ? ViewStatus::kHeldNotObservable
                 : problem.camera_fixed[i] ? ViewStatus::kHeldTooFewObservations
                                           : ViewStatus::kRefined;
      v.refined = v.status == ViewStatus::kRefined;
      v.uncertainty = not_observable[i] ? held_uncertainty[i] : problem.uncertainty[i];
      v.note = not_observable[i] ? held_note[i]
               : problem.camera_fixed[i]
                   ? "fewer than " + std::to_string(options.min_observations_per_view) + " observations"
                   : "";
      if (not_observable[i]) ++summary.views_not_observable;
      v.rms_before_px = Rms(per_view_before[i]);
      v.rms_after_px = Rms(per_view_after[i]);
      const std::vector<double> q = Quantiles(per_view_after[i]);
      v.median_after_px = q.empty() ? 0.0 : q[0];
      v.max_after_px = per_view_after[i].empty() ? 0.0 : *std::max_element(per_view_after[i].begin(), per_view_after[i].end());
      const Rigid3d& given = given_cameras[i].cam_from_world;
      const Rigid3d& refined = problem.cameras[i].cam_from_world;
      v.rotation_change_deg = RotationAngle(given.rotation, refined.rotation) * kRadToDeg;
      v.center_change_m = (given.Inverse().translation - refined.Inverse().translation).norm();
    }
  }
  result.points = problem.points;
  result.point_on_table = problem.on_table;

  double max_rotation_change = 0.0, max_center_change = 0.0;
  for (const auto& v : summary.views) {
    max_rotation_change = std::max(max_rotation_change, v.rotation_change_deg);
    max_center_change = std::max(max_center_change, v.center_change_m);
  }
  const std::string rms_text = "reprojection RMS " + Fixed(summary.rms_before_px, 3) + " px with the given poses, " +
                               Fixed(summary.rms_after_px, 3) + " px refined, over " +
                               std::to_string(summary.observations) + " observations of " +
                               std::to_string(problem.points.size()) + " tracks";
  if (max_rotation_change > options.max_rotation_change_deg || max_center_change > options.max_center_change_m) {
    return keep_input(PoseRefinementStatus::kKeptSolverFailed,
                      "the refined poses moved implausibly far from the given ones (up to " +
                          Fixed(max_rotation_change, 2) + " deg, " + Fixed(max_center_change * 1000, 1) +
                          " mm; limits " + Fixed(options.max_rotation_change_deg, 1) + " deg, " +
                          Fixed(options.max_center_change_m * 1000, 1) + " mm); the input poses are kept (" +
                          rms_text + ")");
  }
  if (!(summary.rms_after_px < (1.0 - options.min_rms_improvement) * summary.rms_before_px)) {
    return keep_input(PoseRefinementStatus::kKeptAlreadyConsistent,
                      "the given poses already agree with the images (" + rms_text +
                          ", improvement below " + Fixed(100 * options.min_rms_improvement, 0) +
                          "%); the input poses are kept unchanged");
  }
  for (std::size_t i = 0; i < num_views; ++i) result.cam_from_world[i] = problem.cameras[i].cam_from_world;
  summary.status = PoseRefinementStatus::kRefined;
  int held = 0;
  for (const auto& v : summary.views) held += v.refined ? 0 : 1;
  summary.message = "poses refined: " + rms_text + "; largest change " + Fixed(max_rotation_change, 3) +
                    " deg, " + Fixed(max_center_change * 1000, 2) + " mm" +
                    (summary.table_constraint_used
                         ? "; table plane (" + std::to_string(summary.table_points) +
                               " points) fixed tilt " + Fixed(summary.table_tilt_before_deg, 3) +
                               " deg and height " + Fixed(summary.table_height_before_m * 1000, 2) + " mm"
                         : "; no table plane found: tilt and height held by the priors only") +
                    (held > 0 ? "; " + std::to_string(held) + " view(s) held at the given pose (" +
                                    std::to_string(summary.views_not_observable) + " not observable)"
                              : "");
  summary.time_ms = watch.ElapsedMs();
  return result;
}

}  // namespace fvg
