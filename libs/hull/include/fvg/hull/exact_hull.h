#pragma once
// Exact polyhedral visual hull (stage 6): the intersection of the viewing cones of the
// silhouette polygons, cut by a bounding box, as a closed triangle mesh. "Exact" is with respect
// to the polygons (see polygons.h for how masks become polygons) and to the box.
//
// Three algorithms (docs/exact-hull.md), all cut by the same bounding region:
//  - kViewingEdges (default, output-sensitive): in the spirit of Franco and Boyer's exact
//    polyhedral visual hull. The viewing edges (the parts of every polygon vertex's ray inside all
//    other cones and the box) and the box edges' parts inside all cones are computed first; from
//    their endpoints every other hull edge (the intersection of two cone faces, or of a cone face
//    and a box face) is followed to its first crossing with another plane (a triple point, a ray,
//    the box); every plane's edges then form its face cycles, which are triangulated. Every
//    decision (the side of a plane, the order of crossings along a line) is the sign of a
//    determinant of plane coefficients, exact polynomials of the input doubles, evaluated on
//    intervals with an exact fallback (CGAL::Mpzf); vertices are named by the three planes they
//    lie on, and exact coincidences (four planes through a point, a ray through a vertex of
//    another view) are resolved by one symbolic perturbation of the planes (Simulation of
//    Simplicity), so the mesh is closed and manifold by construction.
//  - kFaces (slower reference): every cone face (and every face of the bounding box) is
//    clipped to the box, then, in that face's plane, intersected with every other cone: the
//    other cones' faces that cross it are lifted into the plane as segments, a 2D arrangement of
//    them is built with CGAL (EPECK), each cell is classified by parity from one tested seed
//    point, and the cells inside every cone are the hull's faces there. Vertices are identified
//    across faces by their exact coordinates. It can leave open edges on degenerate input
//    (status kNotClosed, or a corefinement result with status kOkAfterFallback when
//    ExactHullOptions::fallback_to_corefinement).
//  - kCorefinement (slowest, obviously correct): each cone is built as a closed polyhedron
//    (truncated before the box and beyond it) and the box is intersected with the cones one
//    after the other with CGAL PMP::corefine_and_compute_intersection (EPECK Surface_mesh).
// Volumes are computed from the rounded double coordinates of the result.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "fvg/hull/polygons.h"
#include "fvg/io/mesh_io.h"

namespace fvg {

struct AxisBox {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
  bool IsValid(std::string* why = nullptr) const;
  // The cube circumscribing a sphere, enlarged by `relative_margin` of the radius.
  static AxisBox AroundSphere(const Eigen::Vector3d& center, double radius, double relative_margin = 0.0);
  Eigen::Vector3d Size() const { return max - min; }
};

enum class ExactHullAlgorithm { kViewingEdges, kFaces, kCorefinement };
// "viewing-edges" | "faces" | "corefinement"; throws fvg::Error otherwise.
ExactHullAlgorithm ParseExactHullAlgorithm(const std::string& text);
std::string ToString(ExactHullAlgorithm algorithm);

struct ExactHullOptions {
  ExactHullAlgorithm algorithm = ExactHullAlgorithm::kViewingEdges;
  // kViewingEdges: the views' viewing edges in parallel; kFaces: the faces in parallel.
  // 0 = all hardware threads (TBB).
  int num_threads = 1;
  // kCorefinement: intersect the cones in order of increasing polygon area (smallest cone first).
  bool order_by_area = true;
  // kFaces: the arrangements' input points evaluate exactly from the input doubles (Mpzf, one
  // rational division per coordinate) instead of through CGAL's lazy construction DAGs. Same
  // exact values, same mesh; false = the lazy-DAG points, kept to compare against.
  bool direct_exact_points = true;
  // kFaces: when its mesh is not closed, compute the corefinement instead (status
  // kOkAfterFallback, the message says why).
  bool fallback_to_corefinement = false;
  // Progress with rate and eta on stderr (fvg::Progress) for hulls that run over a second:
  // kViewingEdges per view of viewing edges, then per traced edge; kFaces per face;
  // kCorefinement per cone.
  bool progress = true;
  bool Check(std::string* why = nullptr) const;
};

enum class ExactHullStatus {
  kOk,                // closed manifold mesh with positive volume
  kOkAfterFallback,   // kFaces was not closed; the mesh is the corefinement's (closed), see message
  kEmpty,             // the cones do not intersect inside the box (or a silhouette is empty)
  kNotClosed,         // the mesh has boundary or non-manifold edges (kFaces on degenerate input)
  kFailed,            // CGAL reported a failure (corefinement) or an internal check failed, see message
};
std::string ToString(ExactHullStatus status);

struct ExactHullSummary {
  ExactHullAlgorithm algorithm = ExactHullAlgorithm::kViewingEdges;
  ExactHullStatus status = ExactHullStatus::kEmpty;
  std::string message;        // why it ended so, human readable
  double time_ms = 0.0;       // total
  double volume = 0.0;        // m^3, from the double coordinates (divergence theorem)
  double area = 0.0;          // m^2
  std::size_t num_vertices = 0;
  std::size_t num_faces = 0;  // triangles
  std::size_t open_edges = 0; // boundary or non-manifold edges (0 when closed)
  std::size_t cone_faces = 0;        // candidate planes (cone faces + bounding planes)
  std::size_t faces_on_hull = 0;     // planes that carry a face of the hull
  std::size_t segments = 0;          // kFaces: lifted segments inserted in all arrangements
  std::size_t polygon_edges = 0;     // total edges of all views' polygons
  // kViewingEdges:
  std::size_t viewing_edges = 0;     // hull edges on polygon vertices' rays (and on the box's edges)
  std::size_t traced_edges = 0;      // the other hull edges, followed from vertex to vertex
  std::size_t exact_predicates = 0;  // signs the interval filters left to exact arithmetic
  std::size_t perturbed_predicates = 0;  // of those, exactly degenerate ones (decided by the perturbation)
  std::size_t degenerate_faces = 0;  // faces whose rounded vertices allowed no valid triangulation (still closed)

  // A closed manifold mesh (also after the fallback; `status` and `message` say which).
  bool Ok() const { return status == ExactHullStatus::kOk || status == ExactHullStatus::kOkAfterFallback; }
};

// The hull of `views` (at least one) cut by `box` with options.algorithm. Throws fvg::Error on
// invalid options, an invalid box or camera. Empty or not-closed results are not exceptions:
// see summary->status and message.
TriangleMesh ComputeExactVisualHull(const std::vector<ViewPolygons>& views, const AxisBox& box,
                                    const ExactHullOptions& options = {},
                                    ExactHullSummary* summary = nullptr);

// The algorithms directly (no fallback).
TriangleMesh ComputeExactVisualHullViewingEdges(const std::vector<ViewPolygons>& views, const AxisBox& box,
                                                const ExactHullOptions& options, ExactHullSummary* summary);
TriangleMesh ComputeExactVisualHullFaces(const std::vector<ViewPolygons>& views, const AxisBox& box,
                                         int num_threads, ExactHullSummary* summary);
TriangleMesh ComputeExactVisualHullFaces(const std::vector<ViewPolygons>& views, const AxisBox& box,
                                         const ExactHullOptions& options, ExactHullSummary* summary);
TriangleMesh ComputeExactVisualHullCorefinement(const std::vector<ViewPolygons>& views,
                                                const AxisBox& box, bool order_by_area,
                                                ExactHullSummary* summary, bool progress = false);

namespace hull_detail {
// Depth (along the optical axis) of the near plane that clips the box for camera `camera`, and
// whether it cuts the box at all (false: the whole box lies beyond it). Shared by both
// algorithms so that they cut the same region.
double NearDepth(const Camera& camera, const AxisBox& box, bool* cuts_box);
double FarDepth(const Camera& camera, const AxisBox& box);
// Views whose region counts everything outside the image as inside (ViewPolygons::inverted) also
// cut the hull by their image frustum when their silhouette does not touch the image border (the
// object is then inside the frustum) or when the frustum contains the box's inscribed sphere
// (the bounding sphere when the box is AxisBox::AroundSphere): what they cut holds no object
// point. Both algorithms cut the same region.
bool CutByFrustum(const ViewPolygons& view, const AxisBox& box);
// World directions (camera frame z = 1) of the image corners (-0.5,-0.5), (w-0.5,-0.5),
// (w-0.5,h-0.5), (-0.5,h-0.5): the image lies on the left of each consecutive pair.
std::array<Eigen::Vector3d, 4> FrustumCornerDirections(const Camera& camera);
void FillSummaryFromMesh(const TriangleMesh& mesh, ExactHullSummary* summary);
}  // namespace hull_detail

}  // namespace fvg
