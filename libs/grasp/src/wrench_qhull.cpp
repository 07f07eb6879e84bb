// Ferrari-Canny epsilon (L1) with qhull (reentrant libqhull_r): kept in one file.
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "fvg/core/error.h"
#include "fvg/core/parallel.h"
#include "fvg/grasp/quality.h"

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace fvg {

bool WrenchQualityOptions::Check(std::string* why) const {
  auto fail = [&](const char* m) { if (why) *why = m; return false; };
  if (!(friction >= 0.0) || !std::isfinite(friction)) return fail("friction coefficient must be >= 0");
  if (cone_edges < 3) return fail("friction cones need at least 3 edges");
  if (!std::isfinite(torque_scale) || torque_scale < 0.0) return fail("torque scale must be finite and >= 0");
  if (!(up.norm() > 0.0)) return fail("cone reference 'up' must be non-zero");
  if (!(normal_margin_deg >= 0.0 && normal_margin_deg < 90.0)) return fail("the normal error margin must be in [0, 90) deg");
  return true;
}

Eigen::MatrixXd PrimitiveWrenches(const std::vector<Eigen::Vector3d>& positions,
                                  const std::vector<Eigen::Vector3d>& normals,
                                  const Eigen::Vector3d& torque_origin, const WrenchQualityOptions& options) {
  Require(positions.size() == normals.size() && !positions.empty(), "PrimitiveWrenches: one normal per contact");
  Require(options.torque_scale > 0.0,
          "wrench quality: the torque scale must be positive (one length per object, e.g. its largest radius)");
  const double scale = options.torque_scale;
  const int m = options.cone_edges;
  Eigen::MatrixXd wrenches(6, static_cast<int>(positions.size()) * m);
  const Eigen::Vector3d up = options.up.normalized();
  for (std::size_t j = 0; j < positions.size(); ++j) {
    const Eigen::Vector3d n = normals[j].normalized();
    Eigen::Vector3d t1 = up - up.dot(n) * n;
    if (t1.norm() < 1e-9) t1 = Eigen::Vector3d::UnitX() - n.x() * n;
    t1.normalize();
    const Eigen::Vector3d t2 = n.cross(t1);
    const Eigen::Vector3d r = positions[j] - torque_origin;
    for (int k = 0; k < m; ++k) {
      const double theta = 2.0 * M_PI * k / m;
      // Force pushes into the object (against the outward normal), unit normal component.
      const Eigen::Vector3d f = -n + options.friction * (std::cos(theta) * t1 + std::sin(theta) * t2);
      wrenches.col(static_cast<int>(j) * m + k).head<3>() = f;
      wrenches.col(static_cast<int>(j) * m + k).tail<3>() = r.cross(f) / scale;
    }
  }
  return wrenches;
}

namespace {

// Force closure and epsilon of the primitive wrenches (6 x count).
WrenchQuality HullQuality(const Eigen::MatrixXd& wrenches) {
  WrenchQuality quality;
  const int count = static_cast<int>(wrenches.cols());
  if (count < 7) {
    quality.message = "fewer than 7 primitive wrenches cannot enclose the origin in 6-D";
    return quality;
  }
  std::vector<coordT> points(static_cast<std::size_t>(6) * count);
  for (int c = 0; c < count; ++c)
    for (int r = 0; r < 6; ++r) points[static_cast<std::size_t>(c) * 6 + r] = wrenches(r, c);

  qhT qh_storage;
  qhT* qh = &qh_storage;
  // qhull reports errors there, we report our own; opened once (stdio locks its writes), not per
  // hull (an open and a close each time).
  static FILE* const sink = std::fopen("/dev/null", "w");
  qh_zero(qh, sink);
  // No "Qt": triangulating the merged facets only splits each into simplices on the same
  // hyperplane, so epsilon and closure are the same, at 1.7x the time (24 wrenches: 2.3 against
  // 1.3 ms); hull_facets counts the merged facets.
  char command[] = "qhull";
  const int exit_code = qh_new_qhull(qh, 6, count, points.data(), False, command, nullptr, sink);
  if (exit_code != 0) {
    quality.message = "qhull could not build a 6-D hull (wrenches span fewer than 6 dimensions)";
  } else {
    double epsilon = std::numeric_limits<double>::infinity();
    bool inside = true;
    facetT* facet;
    FORALLfacets {
      ++quality.hull_facets;
      // Hyperplane normal . x + offset = 0, outward normal: the origin's distance is -offset.
      const double distance = -facet->offset;
      if (!(distance > 1e-12)) inside = false;
      epsilon = std::min(epsilon, distance);
    }
    quality.force_closure = inside && quality.hull_facets > 0;
    quality.epsilon_l1 = quality.force_closure ? epsilon : 0.0;
    if (!quality.force_closure) quality.message = "the origin is not strictly inside the wrench hull";
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  return quality;
}

// The narrowed cones' friction coefficient mu' = tan(atan(mu) - margin) (0 when the margin
// closes them), and whether robust force closure is their hull's (a margin that leaves them
// open).
struct NarrowedCones {
  WrenchQualityOptions options;
  bool robust_test = false;
};
NarrowedCones Narrowed(const WrenchQualityOptions& options) {
  NarrowedCones n{options, false};
  const double half_angle = std::atan(options.friction) - options.normal_margin_deg * M_PI / 180.0;
  n.options.friction = half_angle > 0.0 ? std::tan(half_angle) : 0.0;
  n.robust_test = options.normal_margin_deg > 0.0 && n.options.friction > 0.0;
  return n;
}

}  // namespace

bool RobustForceClosure(const std::vector<Eigen::Vector3d>& positions, const std::vector<Eigen::Vector3d>& normals,
                        const Eigen::Vector3d& torque_origin, const WrenchQualityOptions& options) {
  std::string why;
  Require(options.Check(&why), "wrench quality: ", why);
  const NarrowedCones narrowed = Narrowed(options);
  // A margin that closes the cones (mu' = 0) leaves no robust closure (as EvaluateWrenchQuality).
  if (options.normal_margin_deg > 0.0 && !narrowed.robust_test) return false;
  const WrenchQualityOptions& cones = narrowed.robust_test ? narrowed.options : options;
  return HullQuality(PrimitiveWrenches(positions, normals, torque_origin, cones)).force_closure;
}

WrenchQuality EvaluateWrenchQuality(const std::vector<Eigen::Vector3d>& positions,
                                    const std::vector<Eigen::Vector3d>& normals,
                                    const Eigen::Vector3d& torque_origin, const WrenchQualityOptions& options,
                                    bool concurrent_hulls) {
  std::string why;
  Require(options.Check(&why), "wrench quality: ", why);
  const NarrowedCones cones = Narrowed(options);
  const WrenchQualityOptions& narrowed = cones.options;
  const bool robust_test = cones.robust_test;
  WrenchQuality quality;
  bool narrowed_closure = false;
  if (concurrent_hulls && robust_test) {
    ForEachInParallel(2, [&](std::size_t k) {
      if (k == 0)
        quality = HullQuality(PrimitiveWrenches(positions, normals, torque_origin, options));
      else
        narrowed_closure = HullQuality(PrimitiveWrenches(positions, normals, torque_origin, narrowed)).force_closure;
    });
  } else {
    quality = HullQuality(PrimitiveWrenches(positions, normals, torque_origin, options));
    if (quality.force_closure && robust_test)
      narrowed_closure = HullQuality(PrimitiveWrenches(positions, normals, torque_origin, narrowed)).force_closure;
  }
  quality.torque_scale = options.torque_scale;
  quality.normal_margin_deg = options.normal_margin_deg;
  quality.robust_force_closure = quality.force_closure;
  if (quality.force_closure && options.normal_margin_deg > 0.0)
    quality.robust_force_closure = robust_test && narrowed_closure;
  return quality;
}

}  // namespace fvg
