#pragma once
// Camera stations (paper Fig. 2, stage 1) and generic layouts. Every station looks at a
// centre point; poses are cam_from_world with the OpenCV camera convention (+z forward, y down).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "fvg/core/rigid3.h"

namespace fvg {

struct StationOptions {
  bool include_top = true;        // station 0: straight down from the top
  double top_distance = 0.4;      // height of the top view above the centre (m)
  int n1 = 4;                     // first ring
  double alpha1_deg = 45.0;       // angle between the optical axis and the vertical z axis
  double r1 = 0.0;                // ring radius (m); <= 0 means distance * sin(alpha1)
  int n2 = 8;                     // second ring
  double alpha2_deg = 80.0;
  double r2 = 0.0;                // <= 0 means distance * sin(alpha2)
  double distance = 0.4;          // camera-to-centre distance used when r1/r2 are not given
  double azimuth1_deg = 0.0;      // azimuth of the first station of ring 1 (from +x, about +z)
  double azimuth2_deg = 22.5;     // ring 2 is offset so its stations fall between ring 1's

  bool Check(std::string* why = nullptr) const;
  int Count() const { return (include_top ? 1 : 0) + n1 + n2; }
};

// One station: the pose plus where it came from (ring 0 = top, 1, 2).
struct Station {
  std::string name;   // "top", "ring1_00", ...
  int ring = 0;
  int index = 0;      // index within its ring
  Rigid3d cam_from_world;
};

// Camera looking from `eye` at `target`. For a camera straight above/below the target (where
// the usual up = +z is degenerate) the image "up" is world +y.
Rigid3d LookAtStation(const Eigen::Vector3d& eye, const Eigen::Vector3d& target);

// The paper's stations: top view, then n1 equally spaced on a circle of radius r1 whose
// cameras' optical axes pass through `center` at angle alpha1 to the vertical (camera height
// above the centre = r1 / tan(alpha1)), then n2 likewise. Throws fvg::Error on bad options.
std::vector<Station> PaperStations(const StationOptions& options, const Eigen::Vector3d& center);

// n stations equally spaced on a horizontal circle of radius `radius` at angle `alpha_deg`
// from the vertical, looking at `center`.
std::vector<Station> RingStations(int n, double radius, double alpha_deg,
                                  const Eigen::Vector3d& center, double azimuth0_deg = 0.0,
                                  int ring_id = 1);
// n stations spread near-uniformly (Fibonacci lattice) on the part of a sphere of radius
// `distance` around `center` whose elevation above the horizontal is in
// [min_elevation_deg, max_elevation_deg], all looking at the centre.
std::vector<Station> SphereStations(int n, double distance, const Eigen::Vector3d& center,
                                    double min_elevation_deg = 10.0,
                                    double max_elevation_deg = 90.0);

std::vector<Rigid3d> Poses(const std::vector<Station>& stations);

}  // namespace fvg
