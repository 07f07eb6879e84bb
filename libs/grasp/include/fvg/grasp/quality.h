#pragma once
// Grasp quality of point contacts (stage 8): the paper's discretised Mirtich-Canny
// indices (CEI, EEGI, the outer triangle / circumscribing prism) and, beyond the paper, the
// Ferrari-Canny epsilon (L1) quality with friction cones and force closure (qhull).
#include <Eigen/Core>
#include <string>
#include <vector>

namespace fvg {

// Geometry of a grasp of n >= 3 point contacts with outward unit normals.
struct GraspGeometry {
  bool degenerate = true;            // contacts (nearly) collinear: no grip plane
  Eigen::Vector3d plane_normal = Eigen::Vector3d::Zero();  // grip plane (unit); 3 contacts: through them,
                                                           // n > 3: least-squares plane
  Eigen::Vector3d plane_point = Eigen::Vector3d::Zero();   // centroid of the contacts
  // CEI: mean over contacts of |alpha_j - 90 deg|, alpha_j = angle(normal_j, plane normal).
  double cei_deg = 0.0;
  // EEGI, 3 contacts: mean over the three pairs of |beta - 120 deg|, beta = angle between the
  // two normals projected on the grip plane. n contacts: mean over the n gaps between
  // consecutive projected normals (sorted by angle) of |gap - 360/n| (equal to the former for
  // three normals that are not all within a half-plane).
  double eegi_deg = 0.0;
  // Outer polygon: the intersection, in the grip plane, of the half-planes bounded by the lines
  // through each contact perpendicular to its projected normal, on the side opposite the normal.
  // For three spread normals it is the paper's outer triangle (the prism's cross-section).
  bool prism_bounded = false;
  double prism_area = 0.0;                        // m^2; 0 when degenerate or unbounded
  std::vector<Eigen::Vector3d> prism_vertices;    // world, counter-clockwise about plane_normal
};

// The angle between two vectors in degrees, [0, 180] (atan2 form: accurate near 0 and 180).
double AngleBetweenDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

// Collinearity tolerance: the grip plane is undefined when the triangle's area is below
// `collinear_tolerance` times the squared longest side.
GraspGeometry EvaluateGraspGeometry(const std::vector<Eigen::Vector3d>& positions,
                                    const std::vector<Eigen::Vector3d>& normals,
                                    double collinear_tolerance = 1e-6);

// The same numbers in two stages for the planner's inner loop, where most combinations fail on
// CEI or EEGI and never need their outer polygon: Indices() fills degenerate, the plane, CEI and
// EEGI; Prism() (after Indices(), same contacts) the outer polygon. Reuses its buffers: no
// allocation after the first calls. One evaluator per thread.
class GraspGeometryEvaluator {
 public:
  void Indices(const Eigen::Vector3d* positions, const Eigen::Vector3d* normals, int count, GraspGeometry* geometry,
               double collinear_tolerance = 1e-6);
  void Prism(GraspGeometry* geometry, bool with_vertices);

 private:
  int count_ = 0;
  bool projection_defined_ = false;
  double scale_ = 0.0;
  Eigen::Vector3d centroid_, e1_, e2_;
  std::vector<Eigen::Vector2d> m_, q_, polygon_, clipped_;
  std::vector<double> angles_;
};

struct WrenchQualityOptions {
  double friction = 0.5;       // Coulomb coefficient mu (> 0 for force closure)
  int cone_edges = 8;          // edges of the polyhedral friction cone (>= 3)
  // Torque scale lambda: torques are divided by this length (metres), so that epsilon is
  // size-free. One length per object, as GraspIt!'s "max radius" or Dex-Net's bounding-box scale:
  // the planner uses the largest distance from the centre to the surface (ObjectTorqueScale in
  // planner.h) when this is 0; a positive value is used as given. EvaluateWrenchQuality needs a
  // positive value.
  double torque_scale = 0.0;
  // Reference "up" for the first cone edge (see docs/planner.md): edge k of contact j is
  // -n_j + mu (cos(2 pi k/m) t1 + sin(2 pi k/m) t2), t1 = the component of `up` orthogonal to
  // n_j, normalised (the x axis when n_j is parallel to up), t2 = n_j x t1.
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  // Normal error margin (deg, in [0, 90)) of robust_force_closure: force closure also with every
  // friction cone narrowed by this angle, mu' = tan(atan(mu) - margin). Cones of half-angle
  // atan(mu) around the true normals contain the narrowed ones around normals estimated within
  // the margin of them, so such a grasp stays force closure for every normal error up to the
  // margin (positions as given). 0: robust_force_closure = force_closure.
  double normal_margin_deg = 0.0;
  bool Check(std::string* why = nullptr) const;
};

struct WrenchQuality {
  bool force_closure = false;   // origin strictly inside the convex hull of the wrenches
  double epsilon_l1 = 0.0;      // radius of the largest origin-centred ball inside the hull (0 if none)
  int hull_facets = 0;
  double torque_scale = 0.0;    // lambda the torques were divided by (m)
  // Force closure with the cones narrowed by options.normal_margin_deg (= force_closure at 0).
  bool robust_force_closure = false;
  double normal_margin_deg = 0.0;
  std::string message;          // why the hull could not be computed, if so
};

// Ferrari-Canny L1 quality: the convex hull (qhull) of the union of the contacts' primitive
// wrenches w = (f, (p - origin) x f / torque_scale), each edge with unit normal component
// (so the hull is the set of wrenches reachable with normal forces summing to at most 1).
// options.torque_scale must be positive (throws fvg::Error otherwise).
// `concurrent_hulls`: with a normal margin, the narrowed cones' hull is built on another core
// while the first is (and dropped when the grasp is not force closure): the same result in
// about half the wall time, for a caller whose other core is idle (the planner's last score).
WrenchQuality EvaluateWrenchQuality(const std::vector<Eigen::Vector3d>& positions,
                                    const std::vector<Eigen::Vector3d>& normals,
                                    const Eigen::Vector3d& torque_origin,
                                    const WrenchQualityOptions& options = {}, bool concurrent_hulls = false);

// EvaluateWrenchQuality(...).robust_force_closure alone, from one hull: with a normal margin the
// narrowed cones' primitive wrenches are convex combinations of the full cones' (each narrowed
// edge lies between a full edge and the normal, which is the mean of the full edges), so their
// hull lies inside the full one and force closure with the narrowed cones implies it with the
// full cones; only the narrowed hull is built. Without a margin, the full cones' hull.
bool RobustForceClosure(const std::vector<Eigen::Vector3d>& positions, const std::vector<Eigen::Vector3d>& normals,
                        const Eigen::Vector3d& torque_origin, const WrenchQualityOptions& options = {});

// The primitive wrenches (6 x (n * cone_edges)), exposed for tests and figures.
Eigen::MatrixXd PrimitiveWrenches(const std::vector<Eigen::Vector3d>& positions,
                                  const std::vector<Eigen::Vector3d>& normals,
                                  const Eigen::Vector3d& torque_origin, const WrenchQualityOptions& options);

}  // namespace fvg
