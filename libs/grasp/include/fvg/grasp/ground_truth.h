#pragma once
// A planned grasp scored on the real object (when a ground-truth surface is known). The planner
// works on the visual hull the silhouettes allow, which contains the object but bulges over its
// cavities and between the views; a fingertip planned over such a bulge closes on air.
//
// The model of a fingertip closing on the object: the fingertip pad is a sphere of the finger's
// link radius r whose centre, as planned, is at contact + r n (n: the planned outward normal).
// The finger closes along -n (the trajectory's final approach, docs/planner.md) until the pad
// touches the true surface; the contact is the touching point and its normal the direction from
// there to the pad's centre, which is the surface normal on a smooth face and, on an edge or a
// thin rim, the member of the edge's normal cone that faces the finger (what a fingertip feels).
// The signed gap is the travel beyond the planned contact (> 0: the finger must go on; < 0: the
// object stands out of the planned surface). The nearest-point model (each contact moved to the
// nearest true point, with the true face normal there) is kept beside it for comparison.
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "fvg/grasp/planner.h"
#include "fvg/grasp/quality.h"

namespace fvg {

// The true surface as the scoring sees it: for a query point, the closest surface point and the
// outward unit normal there (fvg_eval's MeshTrueSurface wraps a mesh), and on which side of the
// surface the query point lies when the query knows it better than the normal tells (at an edge
// or a corner the normal of one of its faces can point away from the query point).
struct TrueSurfacePoint {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  // +1: the query point is outside the object, -1: inside, 0: the sign of (query - point) . normal.
  int side = 0;
};
using TrueSurfaceQuery = std::function<TrueSurfacePoint(const Eigen::Vector3d&)>;

struct GroundTruthOptions {
  double on_air_gap = 0.003;  // m: a pad that touches only after more travel than this closes on air
  // Fingertip pad radius per finger (m; ScorePlanOnMesh takes each finger's link_radius from the
  // hand). Fewer entries than contacts: the last one for the rest; empty or 0: a point fingertip.
  std::vector<double> pad_radius;
  double approach_distance = 0.01;  // m: the pad starts this far back along n (the trajectory's delta_f)
  double max_travel = 0.05;         // m beyond the planned contact: no touch by then is a miss
  double max_back_off = 0.05;       // m: how far the start may back off along n to leave the object
  double touch_tolerance = 1e-6;    // m: the pad touches when its clearance is below this
  int max_steps = 100000;           // sphere-tracing steps per contact (grazing casts take many)
  bool Check(std::string* why = nullptr) const;
  double PadRadius(std::size_t finger) const;
};

// How the pad's cast ended.
enum class PadCast {
  kTouches,       // the pad touched the object within the travel
  kMisses,        // no touch within max_travel: the finger passes beside the object or over a cavity
  kStartsInside,  // the pad overlaps the object even max_back_off back from the planned contact
};
const char* ToString(PadCast cast);

struct GroundTruthContact {
  // The pad model (what the score is made of). For a cast that misses or starts inside, point
  // and normal are the nearest-point model's (the grasp's quality had the finger reached).
  PadCast cast = PadCast::kTouches;
  double pad_radius = 0.0;                           // m
  Eigen::Vector3d point = Eigen::Vector3d::Zero();   // where the pad touches
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // from there to the pad's centre (unit)
  Eigen::Vector3d pad_center = Eigen::Vector3d::Zero();  // at the touch
  // m: travel beyond the planned contact to the touch (+inf: misses; a start inside: the
  // nearest-point signed gap); gap = |signed_gap|.
  double signed_gap = 0.0;
  double gap = 0.0;
  double normal_error_deg = 0.0;  // planned normal against the contact normal
  bool on_air = false;            // misses, or signed_gap > on_air_gap
  int cast_steps = 0;             // sphere-tracing steps taken
  // The nearest-point model: the nearest true point to the planned contact and its face normal.
  Eigen::Vector3d nearest_point = Eigen::Vector3d::Zero();
  Eigen::Vector3d nearest_normal = Eigen::Vector3d::Zero();
  double nearest_gap = 0.0;         // m, |contact - nearest_point|
  double nearest_signed_gap = 0.0;  // m, > 0: the planned contact is outside the object
  double nearest_normal_error_deg = 0.0;
};

// Gaps, on-air count, CEI/EEGI and epsilon of one set of contact points and normals.
struct GroundTruthModelScore {
  double max_gap = 0.0;  // m, over the contacts (+inf when a pad misses)
  int contacts_on_air = 0;
  GraspGeometry geometry;  // CEI, EEGI, outer polygon of the contact points and normals
  WrenchQuality wrench;    // epsilon / force closure there (same torque origin and scale)
};

struct GroundTruthScore {
  std::string source;  // e.g. the mesh file
  std::vector<GroundTruthContact> contacts;
  // The pad model's figures (the score).
  double max_gap = 0.0;  // m, over the contacts (+inf when a pad misses)
  int contacts_on_air = 0;
  GraspGeometry geometry;
  WrenchQuality wrench;
  GroundTruthModelScore nearest;  // the nearest-point model, for comparison
  Eigen::Vector3d torque_origin = Eigen::Vector3d::Zero();
  double on_air_gap = 0.0;
  double approach_distance = 0.0;
  double max_travel = 0.0;
  // Force closure on the object and every pad touching within on_air_gap of the planned contact.
  bool Holds() const { return wrench.force_closure && contacts_on_air == 0 && max_gap <= on_air_gap; }
};

// The sphere cast of one pad: a sphere of `pad_radius` whose centre moves from
// contact + (pad_radius + approach_distance) n along -n (n unit), by sphere tracing on `truth`
// (the distance to the surface is 1-Lipschitz, so a step of the clearance never passes through
// it). A start that overlaps the object backs off along n first. Fills the pad fields of the
// result (cast, point, normal, pad_center, signed_gap, gap, normal_error_deg, on_air, cast_steps).
GroundTruthContact CastPadOnTruth(const Eigen::Vector3d& contact, const Eigen::Vector3d& normal, double pad_radius,
                                  const TrueSurfaceQuery& truth, const GroundTruthOptions& options);

// `wrench.torque_scale` must be positive: pass the planner's (PlannerResult::torque_scale) so
// that epsilon here and on the reconstruction are on one scale. The true normals carry no
// estimation error to tolerate: epsilon and force closure use the exact cones.
GroundTruthScore ScoreGraspOnGroundTruth(const Grasp& grasp, const TrueSurfaceQuery& truth,
                                         const Eigen::Vector3d& torque_origin, const WrenchQualityOptions& wrench,
                                         const GroundTruthOptions& options = {});

}  // namespace fvg
