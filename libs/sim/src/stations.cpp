#include "fvg/sim/stations.h"

#include <cmath>
#include <numbers>
#include <cstdio>

#include "fvg/core/camera.h"
#include "fvg/core/error.h"
#include "fvg/core/limits.h"

namespace fvg {
namespace {
double Rad(double deg) { return deg * std::numbers::pi / 180.0; }

std::string StationName(int ring, int index) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "ring%d_%02d", ring, index);
  return buffer;
}
}  // namespace

bool StationOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (n1 < 0 || n2 < 0) return fail("n1 and n2 must be >= 0");
  if (Count() < 1) return fail("no stations (top view off and n1 = n2 = 0)");
  if (!limits::kViews.Allows(static_cast<double>(n1) + n2 + 1))
    return fail("stations: " + limits::kViews.Message(static_cast<double>(n1) + n2 + 1));
  if (!(top_distance > 0) && include_top) return fail("top distance must be positive");
  if (n1 > 0 && !(alpha1_deg > 0 && alpha1_deg < 180))
    return fail("alpha1 must be in (0, 180) degrees");
  if (n2 > 0 && !(alpha2_deg > 0 && alpha2_deg < 180))
    return fail("alpha2 must be in (0, 180) degrees");
  if (!std::isfinite(r1) || !std::isfinite(r2)) return fail("r1 and r2 must be finite");
  if ((r1 <= 0 || r2 <= 0) && !(distance > 0))
    return fail("distance must be positive when r1 or r2 is not given");
  if (!std::isfinite(azimuth1_deg) || !std::isfinite(azimuth2_deg))
    return fail("azimuths must be finite");
  return true;
}

Rigid3d LookAtStation(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d forward = target - eye;
  Require(forward.norm() > 1e-12, "LookAtStation: eye and target coincide");
  const double vertical = std::abs(forward.normalized().z());
  return LookAt(eye, target, vertical > 1.0 - 1e-9 ? Eigen::Vector3d::UnitY()
                                                  : Eigen::Vector3d::UnitZ());
}

std::vector<Station> RingStations(int n, double radius, double alpha_deg,
                                  const Eigen::Vector3d& center, double azimuth0_deg,
                                  int ring_id) {
  Require(n >= 0, "RingStations: n must be >= 0");
  Require(radius > 0, "RingStations: radius must be positive");
  Require(alpha_deg > 0 && alpha_deg < 180, "RingStations: alpha must be in (0, 180) degrees");
  std::vector<Station> stations;
  // The optical axis through the centre makes angle alpha with the vertical, so the camera is
  // radius / tan(alpha) above the centre.
  const double height = radius / std::tan(Rad(alpha_deg));
  for (int i = 0; i < n; ++i) {
    const double azimuth = Rad(azimuth0_deg) + 2.0 * std::numbers::pi * i / n;
    const Eigen::Vector3d eye =
        center + Eigen::Vector3d(radius * std::cos(azimuth), radius * std::sin(azimuth), height);
    stations.push_back({StationName(ring_id, i), ring_id, i, LookAtStation(eye, center)});
  }
  return stations;
}

std::vector<Station> PaperStations(const StationOptions& options, const Eigen::Vector3d& center) {
  std::string why;
  if (!options.Check(&why)) throw Error("station options: " + why);
  Require(center.allFinite(), "station centre must be finite");
  std::vector<Station> stations;
  if (options.include_top) {
    stations.push_back({"top", 0, 0,
                        LookAtStation(center + Eigen::Vector3d(0, 0, options.top_distance), center)});
  }
  const double r1 = options.r1 > 0 ? options.r1 : options.distance * std::sin(Rad(options.alpha1_deg));
  const double r2 = options.r2 > 0 ? options.r2 : options.distance * std::sin(Rad(options.alpha2_deg));
  if (options.n1 > 0) {
    for (auto& s : RingStations(options.n1, r1, options.alpha1_deg, center, options.azimuth1_deg, 1))
      stations.push_back(std::move(s));
  }
  if (options.n2 > 0) {
    for (auto& s : RingStations(options.n2, r2, options.alpha2_deg, center, options.azimuth2_deg, 2))
      stations.push_back(std::move(s));
  }
  return stations;
}

std::vector<Station> SphereStations(int n, double distance, const Eigen::Vector3d& center,
                                    double min_elevation_deg, double max_elevation_deg) {
  Require(n >= 1, "SphereStations: n must be >= 1");
  Require(distance > 0, "SphereStations: distance must be positive");
  Require(min_elevation_deg >= -90 && max_elevation_deg <= 90 &&
              min_elevation_deg <= max_elevation_deg,
          "SphereStations: need -90 <= min elevation <= max elevation <= 90");
  // Fibonacci lattice restricted to the band: z = sin(elevation) uniform gives equal areas.
  const double z_lo = std::sin(Rad(min_elevation_deg)), z_hi = std::sin(Rad(max_elevation_deg));
  const double golden_angle = std::numbers::pi * (3.0 - std::sqrt(5.0));
  std::vector<Station> stations;
  for (int i = 0; i < n; ++i) {
    const double z = n == 1 ? z_hi : z_hi - (z_hi - z_lo) * (i + 0.5) / n;
    const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double azimuth = golden_angle * i;
    const Eigen::Vector3d eye =
        center + distance * Eigen::Vector3d(rho * std::cos(azimuth), rho * std::sin(azimuth), z);
    char name[32];
    std::snprintf(name, sizeof(name), "sphere_%02d", i);
    stations.push_back({name, 1, i, LookAtStation(eye, center)});
  }
  return stations;
}

std::vector<Rigid3d> Poses(const std::vector<Station>& stations) {
  std::vector<Rigid3d> poses;
  poses.reserve(stations.size());
  for (const auto& s : stations) poses.push_back(s.cam_from_world);
  return poses;
}

}  // namespace fvg
