#pragma once
// Synthetic ground truth for the pose-refinement tests, independent of the code under test:
// cameras on the paper's stations (top + rings at 45 and 80 degrees), a sphere resting on the
// table z = 0, points on both, projections with the true cameras, and robot-like pose errors
// (per-view random plus a shared camera-frame hand-eye offset).
#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "fvg/calib/bundle_adjustment.h"
#include "fvg/calib/pose_errors.h"
#include "fvg/calib/tracks.h"
#include "fvg/core/camera.h"
#include "fvg/sim/render_dataset.h"  // DefaultIntrinsics

namespace fvg::testing {

constexpr double kTestPi = 3.14159265358979323846;

// The upper median (element n / 2 of the sorted values).
inline double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Top view plus rings (n1 at alpha1, n2 at alpha2), `distance` from `center`.
inline std::vector<Camera> StationCameras(const CameraIntrinsics& intrinsics, int n1, int n2,
                                          double alpha1_deg = 45, double alpha2_deg = 80,
                                          double distance = 0.4,
                                          const Eigen::Vector3d& center = Eigen::Vector3d(0, 0, 0.05)) {
  std::vector<Camera> cameras;
  cameras.push_back({intrinsics, LookAt(center + Eigen::Vector3d(0, 0, distance), center)});
  auto ring = [&](int n, double alpha_deg, double azimuth0_deg) {
    const double alpha = alpha_deg * kTestPi / 180;
    for (int k = 0; k < n; ++k) {
      const double az = (azimuth0_deg + 360.0 * k / n) * kTestPi / 180;
      const Eigen::Vector3d eye = center + distance * Eigen::Vector3d(std::sin(alpha) * std::cos(az),
                                                                      std::sin(alpha) * std::sin(az),
                                                                      std::cos(alpha));
      cameras.push_back({intrinsics, LookAt(eye, center)});
    }
  };
  ring(n1, alpha1_deg, 0);
  ring(n2, alpha2_deg, 22.5);
  return cameras;
}

inline Eigen::Vector3d RandomUnit(std::mt19937_64* rng) {
  std::normal_distribution<double> g(0, 1);
  Eigen::Vector3d v(g(*rng), g(*rng), g(*rng));
  return v.normalized();
}

struct SyntheticScene {
  std::vector<Eigen::Vector3d> points;
  std::vector<bool> on_table;
  std::vector<Track> tracks;
  std::vector<int> track_point;  // index into points of each track
};

// A sphere of `radius` resting on the table at the origin, `object_points` on it and
// `table_points` on the table within `table_radius`; tracks observe every visible point (in
// front of the camera, inside the image, not hidden by the sphere, facing the camera) with
// Gaussian pixel noise.
inline SyntheticScene MakeSyntheticScene(const std::vector<Camera>& cameras, int object_points,
                                         int table_points, double pixel_noise, std::uint64_t seed,
                                         double radius = 0.05, double table_radius = 0.15) {
  std::mt19937_64 rng(seed);
  const Eigen::Vector3d sphere_center(0, 0, radius);
  SyntheticScene scene;
  for (int k = 0; k < object_points; ++k) {
    Eigen::Vector3d d = RandomUnit(&rng);
    if (d.z() < -0.8) d.z() = -d.z();  // avoid the hidden contact region
    scene.points.push_back(sphere_center + radius * d);
    scene.on_table.push_back(false);
  }
  std::uniform_real_distribution<double> u(-table_radius, table_radius);
  while (static_cast<int>(scene.points.size()) < object_points + table_points) {
    const Eigen::Vector3d p(u(rng), u(rng), 0.0);
    if (p.head<2>().norm() > table_radius || p.head<2>().norm() < radius * 1.05) continue;
    scene.points.push_back(p);
    scene.on_table.push_back(true);
  }
  std::normal_distribution<double> noise(0.0, pixel_noise);
  for (std::size_t j = 0; j < scene.points.size(); ++j) {
    const Eigen::Vector3d& x = scene.points[j];
    Track track;
    track.label = scene.on_table[j] ? TrackLabel::kBackground : TrackLabel::kObject;
    for (std::size_t i = 0; i < cameras.size(); ++i) {
      const Camera& cam = cameras[i];
      const Eigen::Vector3d c = cam.Center();
      if (cam.Depth(x) < 0.05) continue;
      if (!scene.on_table[j] && (c - x).dot(x - sphere_center) <= 0.2 * radius * (c - x).norm()) continue;
      if (scene.on_table[j]) {
        // Hidden by the sphere? Ray x -> c against the sphere.
        const Eigen::Vector3d dir = (c - x).normalized();
        const Eigen::Vector3d oc = x - sphere_center;
        const double b = oc.dot(dir);
        const double disc = b * b - (oc.squaredNorm() - radius * radius);
        if (disc > 0 && -b - std::sqrt(disc) > 0) continue;
      }
      const auto pixel = cam.ProjectWorld(x);
      if (!pixel || !cam.intrinsics.InImage(*pixel)) continue;
      track.observations.push_back(
          {static_cast<int>(i), -1, *pixel + Eigen::Vector2d(noise(rng), noise(rng))});
    }
    if (track.observations.size() >= 2) {
      scene.tracks.push_back(track);
      scene.track_point.push_back(static_cast<int>(j));
    }
  }
  return scene;
}

// world_from_cam_given = world_from_cam_true * E * (per-view error in rotation and centre):
// rotation error exactly `rotation_deg`, centre moved exactly `center_m` (random directions).
inline std::vector<Camera> PerturbCameras(const std::vector<Camera>& truth, double rotation_deg,
                                          double center_m, double hand_eye_deg, double hand_eye_m,
                                          std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const Eigen::Quaterniond he_rot(Eigen::AngleAxisd(hand_eye_deg * kTestPi / 180, RandomUnit(&rng)));
  const Eigen::Vector3d he_shift = hand_eye_m * RandomUnit(&rng);
  const Rigid3d cam_true_from_cam_given(he_rot, he_shift);
  std::vector<Camera> given;
  for (const Camera& cam : truth) {
    Rigid3d world_from_cam = cam.cam_from_world.Inverse() * cam_true_from_cam_given;
    const Eigen::Quaterniond r(Eigen::AngleAxisd(rotation_deg * kTestPi / 180, RandomUnit(&rng)));
    world_from_cam.rotation = (world_from_cam.rotation * r).normalized();
    world_from_cam.translation += center_m * RandomUnit(&rng);
    given.push_back({cam.intrinsics, world_from_cam.Inverse()});
  }
  return given;
}

inline std::vector<Rigid3d> PosesOf(const std::vector<Camera>& cameras) {
  std::vector<Rigid3d> poses;
  for (const Camera& c : cameras) poses.push_back(c.cam_from_world);
  return poses;
}

// A bundle problem from a synthetic scene: its exact observations, points started at the
// truth, cameras and priors at `given`.
inline BundleProblem BundleProblemFromScene(const SyntheticScene& scene, const std::vector<Camera>& given) {
  BundleProblem problem;
  problem.cameras = given;
  problem.prior_cam_from_world = PosesOf(given);
  for (std::size_t k = 0; k < scene.tracks.size(); ++k) {
    const int p = scene.track_point[k];
    problem.points.push_back(scene.points[p]);
    problem.on_table.push_back(scene.on_table[p]);
    for (const auto& o : scene.tracks[k].observations) problem.observations.push_back({o.view, static_cast<int>(k), o.pixel});
  }
  return problem;
}

// The target: relative rotation (after the best rigid alignment) and relative camera
// centres (after the best similarity alignment: scale is invisible to images and table alike)
// at least `factor` times smaller after refinement.
inline void ExpectRelativeErrorsShrink(const PoseComparison& before, const PoseComparison& after, double factor) {
  EXPECT_LT(after.relative_rigid.rotation_mean_deg * factor, before.relative_rigid.rotation_mean_deg)
      << "before " << before.relative_rigid.rotation_mean_deg << " after " << after.relative_rigid.rotation_mean_deg;
  EXPECT_LT(after.relative_similarity.center_mean_m * factor, before.relative_similarity.center_mean_m)
      << "before " << before.relative_similarity.center_mean_m << " after "
      << after.relative_similarity.center_mean_m;
}

}  // namespace fvg::testing
