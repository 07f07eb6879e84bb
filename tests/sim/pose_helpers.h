#pragma once
// Small pose helpers shared by the sim tests.
#include <Eigen/Core>
#include <numbers>

#include "fvg/core/rigid3.h"

namespace fvg::sim_test {

inline double Deg(double rad) { return rad * 180.0 / std::numbers::pi; }

// The camera's centre in the world.
inline Eigen::Vector3d CenterOf(const Rigid3d& cam_from_world) { return cam_from_world.Inverse().translation; }

}  // namespace fvg::sim_test
