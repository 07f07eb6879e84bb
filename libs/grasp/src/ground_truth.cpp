#include "fvg/grasp/ground_truth.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "fvg/core/error.h"

namespace fvg {

namespace {
TrueSurfacePoint Query(const TrueSurfaceQuery& truth, const Eigen::Vector3d& p) {
  const TrueSurfacePoint q = truth(p);
  Require(q.point.allFinite() && q.normal.allFinite() && q.normal.norm() > 0.5,
          "ground truth: the surface query gave no point or normal");
  return q;
}

bool Outside(const TrueSurfacePoint& q, const Eigen::Vector3d& p) {
  if (q.side != 0) return q.side > 0;
  return (p - q.point).dot(q.normal) >= 0.0;
}

GroundTruthModelScore ScoreContacts(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals,
                                    const Eigen::Vector3d& torque_origin, const WrenchQualityOptions& wrench) {
  GroundTruthModelScore s;
  s.geometry = EvaluateGraspGeometry(points, normals);
  WrenchQualityOptions exact = wrench;
  exact.normal_margin_deg = 0.0;
  s.wrench = EvaluateWrenchQuality(points, normals, torque_origin, exact);
  return s;
}
}  // namespace

const char* ToString(PadCast cast) {
  switch (cast) {
    case PadCast::kTouches: return "touches";
    case PadCast::kMisses: return "misses";
    case PadCast::kStartsInside: return "starts_inside";
  }
  return "unknown";
}

bool GroundTruthOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = "ground truth: " + m;
    return false;
  };
  auto finite_nonnegative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!finite_nonnegative(on_air_gap)) return fail("on_air_gap must be finite and >= 0");
  for (const double r : pad_radius)
    if (!finite_nonnegative(r)) return fail("every pad radius must be finite and >= 0");
  if (!finite_nonnegative(approach_distance)) return fail("approach_distance must be finite and >= 0");
  if (!(std::isfinite(max_travel) && max_travel > 0.0)) return fail("max_travel must be finite and > 0");
  if (!finite_nonnegative(max_back_off)) return fail("max_back_off must be finite and >= 0");
  if (!(std::isfinite(touch_tolerance) && touch_tolerance > 0.0)) return fail("touch_tolerance must be finite and > 0");
  if (max_steps < 1) return fail("max_steps must be >= 1");
  return true;
}

double GroundTruthOptions::PadRadius(std::size_t finger) const {
  if (pad_radius.empty()) return 0.0;
  return pad_radius[std::min(finger, pad_radius.size() - 1)];
}

GroundTruthContact CastPadOnTruth(const Eigen::Vector3d& contact, const Eigen::Vector3d& normal, double pad_radius,
                                  const TrueSurfaceQuery& truth, const GroundTruthOptions& options) {
  Require(normal.norm() > 0.5, "ground truth: a planned contact has no normal to approach along");
  const Eigen::Vector3d n = normal.normalized();
  const double r = pad_radius, tol = options.touch_tolerance;
  GroundTruthContact c;
  c.pad_radius = r;
  // The pad's centre after `travel` beyond the planned contact: contact + (r - travel) n.
  auto center = [&](double travel) -> Eigen::Vector3d { return contact + (r - travel) * n; };

  // Start where the final approach starts; back off while the pad overlaps the object there
  // (the object stands out of the planned surface by more than delta_f).
  double travel = -options.approach_distance;
  const double farthest_back = -options.approach_distance - options.max_back_off;
  bool clear = false;
  while (true) {
    const Eigen::Vector3d p = center(travel);
    const TrueSurfacePoint q = Query(truth, p);
    const double d = (p - q.point).norm();
    ++c.cast_steps;
    const bool outside = Outside(q, p);
    if (outside && d - r > tol) {
      clear = true;
      break;
    }
    if (travel <= farthest_back || c.cast_steps >= options.max_steps) break;
    // Leaving the overlap needs at least r - d (outside) or d + r (inside) along any line; the
    // floor keeps the back-off moving when the pad just touches.
    const double step = std::max(outside ? r - d : r + d, 0.0) + std::max(10.0 * tol, 1e-4);
    travel = std::max(travel - step, farthest_back);
  }
  if (!clear) {
    c.cast = PadCast::kStartsInside;
    return c;
  }

  // Sphere tracing: the clearance d - r is a step that keeps the pad off the surface.
  while (c.cast_steps < options.max_steps && travel <= options.max_travel) {
    const Eigen::Vector3d p = center(travel);
    const TrueSurfacePoint q = Query(truth, p);
    const double d = (p - q.point).norm();
    ++c.cast_steps;
    if (d - r <= tol) {
      c.cast = PadCast::kTouches;
      c.point = q.point;
      // A point fingertip (or a pad too small to give a direction) feels the surface normal.
      c.normal = (r > 0.0 && d > 0.5 * r) ? Eigen::Vector3d((p - q.point) / d) : Eigen::Vector3d(q.normal.normalized());
      c.pad_center = p;
      c.signed_gap = travel;
      c.gap = std::abs(travel);
      c.normal_error_deg = AngleBetweenDeg(n, c.normal);
      c.on_air = c.signed_gap > options.on_air_gap;
      return c;
    }
    travel += d - r;
  }
  c.cast = PadCast::kMisses;
  c.signed_gap = c.gap = std::numeric_limits<double>::infinity();
  c.on_air = true;
  return c;
}

GroundTruthScore ScoreGraspOnGroundTruth(const Grasp& grasp, const TrueSurfaceQuery& truth,
                                         const Eigen::Vector3d& torque_origin, const WrenchQualityOptions& wrench,
                                         const GroundTruthOptions& options) {
  std::string why;
  Require(options.Check(&why), why);
  Require(static_cast<bool>(truth), "ground truth: no surface query");
  Require(grasp.contacts.size() >= 3, "ground truth: a grasp needs at least three contacts");
  GroundTruthScore score;
  score.torque_origin = torque_origin;
  score.on_air_gap = options.on_air_gap;
  score.approach_distance = options.approach_distance;
  score.max_travel = options.max_travel;
  std::vector<Eigen::Vector3d> points, normals, nearest_points, nearest_normals;
  for (std::size_t f = 0; f < grasp.contacts.size(); ++f) {
    const GraspContact& planned = grasp.contacts[f];
    const TrueSurfacePoint q = Query(truth, planned.position);
    const Eigen::Vector3d nearest_normal = q.normal.normalized();
    const Eigen::Vector3d planned_normal = planned.normal.norm() > 0.5 ? Eigen::Vector3d(planned.normal.normalized()) : nearest_normal;
    GroundTruthContact t = CastPadOnTruth(planned.position, planned_normal, options.PadRadius(f), truth, options);
    t.nearest_point = q.point;
    t.nearest_normal = nearest_normal;
    t.nearest_gap = (planned.position - q.point).norm();
    t.nearest_signed_gap = Outside(q, planned.position) ? t.nearest_gap : -t.nearest_gap;
    t.nearest_normal_error_deg = AngleBetweenDeg(planned_normal, nearest_normal);
    if (t.cast != PadCast::kTouches) {  // the quality had the finger reached: the nearest point's
      t.point = t.nearest_point;
      t.normal = t.nearest_normal;
      t.normal_error_deg = t.nearest_normal_error_deg;
      if (t.cast == PadCast::kStartsInside) {
        t.signed_gap = t.nearest_signed_gap;
        t.gap = t.nearest_gap;
      }
    }
    score.max_gap = std::max(score.max_gap, t.gap);
    score.contacts_on_air += t.on_air;
    score.nearest.max_gap = std::max(score.nearest.max_gap, t.nearest_gap);
    score.nearest.contacts_on_air += t.nearest_signed_gap > options.on_air_gap;
    points.push_back(t.point);
    normals.push_back(t.normal);
    nearest_points.push_back(t.nearest_point);
    nearest_normals.push_back(t.nearest_normal);
    score.contacts.push_back(t);
  }
  const GroundTruthModelScore pad = ScoreContacts(points, normals, torque_origin, wrench);
  score.geometry = pad.geometry;
  score.wrench = pad.wrench;
  const GroundTruthModelScore nearest = ScoreContacts(nearest_points, nearest_normals, torque_origin, wrench);
  score.nearest.geometry = nearest.geometry;
  score.nearest.wrench = nearest.wrench;
  return score;
}

}  // namespace fvg
