// Camera stations: angles, radii, spacing and orientation against the paper's definition.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "fvg/core/camera.h"
#include "fvg/sim/render_dataset.h"
#include "pose_helpers.h"
#include "fvg/sim/stations.h"

namespace fvg {
namespace {
using sim_test::CenterOf;
using sim_test::Deg;

// Distance from `point` to the camera's optical axis line.
double DistanceToAxis(const Rigid3d& cam_from_world, const Eigen::Vector3d& point) {
  const Eigen::Vector3d p_cam = cam_from_world * point;
  return p_cam.head<2>().norm();
}

Eigen::Vector3d AxisOf(const Rigid3d& cam_from_world) {
  return cam_from_world.rotation.conjugate() * Eigen::Vector3d::UnitZ();
}

TEST(Stations, PaperDefaults) {
  const Eigen::Vector3d center(0.1, -0.05, 0.06);
  const StationOptions options;
  const auto stations = PaperStations(options, center);
  ASSERT_EQ(stations.size(), 13u);
  // Top view: straight above at top_distance, looking down.
  EXPECT_EQ(stations[0].ring, 0);
  EXPECT_NEAR((CenterOf(stations[0].cam_from_world) - (center + Eigen::Vector3d(0, 0, 0.4))).norm(), 0, 1e-12);
  EXPECT_NEAR(AxisOf(stations[0].cam_from_world).z(), -1.0, 1e-12);

  const double alphas[3] = {0, 45, 80};
  const int counts[3] = {1, 4, 8};
  int seen[3] = {0, 0, 0};
  for (const auto& s : stations) {
    SCOPED_TRACE(s.name);
    const Eigen::Vector3d c = CenterOf(s.cam_from_world);
    const Eigen::Vector3d axis = AxisOf(s.cam_from_world);
    ++seen[s.ring];
    EXPECT_NEAR(DistanceToAxis(s.cam_from_world, center), 0.0, 1e-12);  // axis through centre
    EXPECT_GT((s.cam_from_world * center).z(), 0.0);                      // in front
    // Angle between the optical axis and the vertical z axis (looking down: against -z).
    EXPECT_NEAR(Deg(std::acos(-axis.z())), alphas[s.ring], 1e-9);
    if (s.ring > 0) {
      // Default radius: 0.4 m from the centre, so r = 0.4 sin(alpha).
      EXPECT_NEAR((c - center).norm(), 0.4, 1e-12);
      EXPECT_NEAR((c - center).head<2>().norm(), 0.4 * std::sin(alphas[s.ring] * std::numbers::pi / 180), 1e-12);
    }
    // Image "up" is world up: a point above the centre projects above it (smaller v).
    const Eigen::Vector3d above = s.cam_from_world * (center + Eigen::Vector3d(0, 0, 0.01));
    if (s.ring > 0) {
      EXPECT_LT(above.y() / above.z(), 0.0);
    }
  }
  for (int r = 0; r < 3; ++r) EXPECT_EQ(seen[r], counts[r]);
}

TEST(Stations, RadiiAndSpacingAsRequested) {
  const Eigen::Vector3d center(0, 0, 0.05);
  StationOptions options;
  options.n1 = 5;
  options.alpha1_deg = 30;
  options.r1 = 0.25;
  options.n2 = 7;
  options.alpha2_deg = 70;
  options.r2 = 0.35;
  const auto stations = PaperStations(options, center);
  ASSERT_EQ(stations.size(), 13u);
  std::vector<double> azimuths[3];
  for (const auto& s : stations) {
    if (s.ring == 0) continue;
    const Eigen::Vector3d d = CenterOf(s.cam_from_world) - center;
    const double r = s.ring == 1 ? 0.25 : 0.35, alpha = s.ring == 1 ? 30 : 70;
    EXPECT_NEAR(d.head<2>().norm(), r, 1e-12);
    EXPECT_NEAR(d.z(), r / std::tan(alpha * std::numbers::pi / 180), 1e-12);
    EXPECT_NEAR(Deg(std::acos(-AxisOf(s.cam_from_world).z())), alpha, 1e-9);
    azimuths[s.ring].push_back(std::atan2(d.y(), d.x()));
  }
  for (int ring = 1; ring <= 2; ++ring) {
    const int n = static_cast<int>(azimuths[ring].size());
    for (int i = 0; i < n; ++i) {
      double step = azimuths[ring][(i + 1) % n] - azimuths[ring][i];
      step = std::remainder(step, 2 * std::numbers::pi);
      if (step < 0) step += 2 * std::numbers::pi;
      EXPECT_NEAR(Deg(step), 360.0 / n, 1e-9);
    }
  }
}

TEST(Stations, CentreProjectsToPrincipalPoint) {
  const Eigen::Vector3d center(0, 0, 0.05);
  const CameraIntrinsics k = DefaultIntrinsics(640, 480, 800);
  for (const auto& s : PaperStations({}, center)) {
    const Camera camera{k, s.cam_from_world};
    const auto pixel = camera.ProjectWorld(center);
    ASSERT_TRUE(pixel.has_value());
    EXPECT_NEAR(pixel->x(), 319.5, 1e-9);
    EXPECT_NEAR(pixel->y(), 239.5, 1e-9);
  }
}

TEST(Stations, SphereLayout) {
  const Eigen::Vector3d center(0, 0, 0.05);
  const auto stations = SphereStations(20, 0.5, center, 15, 75);
  ASSERT_EQ(stations.size(), 20u);
  for (const auto& s : stations) {
    const Eigen::Vector3d d = CenterOf(s.cam_from_world) - center;
    EXPECT_NEAR(d.norm(), 0.5, 1e-12);
    const double elevation = Deg(std::asin(d.z() / d.norm()));
    EXPECT_GE(elevation, 15 - 1e-9);
    EXPECT_LE(elevation, 75 + 1e-9);
    EXPECT_NEAR(DistanceToAxis(s.cam_from_world, center), 0.0, 1e-12);
  }
}

TEST(Stations, BadOptionsAreRejected) {
  StationOptions options;
  options.alpha1_deg = 0;
  EXPECT_THROW(PaperStations(options, Eigen::Vector3d::Zero()), std::exception);
  options = {};
  options.n2 = -1;
  EXPECT_THROW(PaperStations(options, Eigen::Vector3d::Zero()), std::exception);
}

}  // namespace
}  // namespace fvg
