// Shared parts of the exact hull (no heavy CGAL headers here).
#include "fvg/hull/exact_hull.h"

#include <cmath>
#include <limits>

#include "fvg/core/error.h"
#include "fvg/core/progress.h"

namespace fvg {

bool AxisBox::IsValid(std::string* why) const {
  if (!min.allFinite() || !max.allFinite()) {
    if (why) *why = "box corners are not finite";
    return false;
  }
  if (!((max - min).minCoeff() > 0.0)) {
    if (why) *why = "box is empty (max <= min on some axis)";
    return false;
  }
  return true;
}

AxisBox AxisBox::AroundSphere(const Eigen::Vector3d& center, double radius, double relative_margin) {
  const double r = radius * (1.0 + relative_margin);
  return {center - Eigen::Vector3d::Constant(r), center + Eigen::Vector3d::Constant(r)};
}

ExactHullAlgorithm ParseExactHullAlgorithm(const std::string& text) {
  if (text == "viewing-edges") return ExactHullAlgorithm::kViewingEdges;
  if (text == "faces") return ExactHullAlgorithm::kFaces;
  if (text == "corefinement") return ExactHullAlgorithm::kCorefinement;
  throw Error("unknown exact hull algorithm '" + text + "' (expected viewing-edges, faces or corefinement)");
}

std::string ToString(ExactHullAlgorithm algorithm) {
  switch (algorithm) {
    case ExactHullAlgorithm::kViewingEdges: return "viewing-edges";
    case ExactHullAlgorithm::kFaces: return "faces";
    case ExactHullAlgorithm::kCorefinement: return "corefinement";
  }
  return "unknown";
}

std::string ToString(ExactHullStatus status) {
  switch (status) {
    case ExactHullStatus::kOk: return "ok";
    case ExactHullStatus::kOkAfterFallback: return "ok-fallback";
    case ExactHullStatus::kEmpty: return "empty";
    case ExactHullStatus::kNotClosed: return "not-closed";
    case ExactHullStatus::kFailed: return "failed";
  }
  return "unknown";
}

bool ExactHullOptions::Check(std::string* why) const {
  if (num_threads < 0) {
    if (why) *why = "num_threads must be >= 0";
    return false;
  }
  return true;
}

namespace hull_detail {

static double MinMaxCornerDepth(const Camera& camera, const AxisBox& box, bool want_max) {
  double best = want_max ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d corner((c & 1) ? box.max.x() : box.min.x(), (c & 2) ? box.max.y() : box.min.y(),
                                 (c & 4) ? box.max.z() : box.min.z());
    const double d = camera.Depth(corner);
    best = want_max ? std::max(best, d) : std::min(best, d);
  }
  return best;
}

double NearDepth(const Camera& camera, const AxisBox& box, bool* cuts_box) {
  const double min_depth = MinMaxCornerDepth(camera, box, false);
  if (min_depth > 0.0) {
    *cuts_box = false;
    return 0.5 * min_depth;
  }
  *cuts_box = true;
  return 1e-3 * box.Size().norm();
}

double FarDepth(const Camera& camera, const AxisBox& box) {
  return 2.0 * std::max(MinMaxCornerDepth(camera, box, true), 1e-3 * box.Size().norm());
}

std::array<Eigen::Vector3d, 4> FrustumCornerDirections(const Camera& camera) {
  const CameraIntrinsics& k = camera.intrinsics;
  const Eigen::Matrix3d world_from_cam = camera.cam_from_world.RotationMatrix().transpose();
  const double xs[4] = {-0.5, k.width - 0.5, k.width - 0.5, -0.5};
  const double ys[4] = {-0.5, -0.5, k.height - 0.5, k.height - 0.5};
  std::array<Eigen::Vector3d, 4> d;
  for (int c = 0; c < 4; ++c)
    d[c] = world_from_cam * Eigen::Vector3d((xs[c] - k.cx) / k.fx, (ys[c] - k.cy) / k.fy, 1.0);
  return d;
}

bool CutByFrustum(const ViewPolygons& view, const AxisBox& box) {
  if (!view.inverted) return false;
  // A silhouette clear of the border: the object is inside the frustum, cutting removes none of it.
  if (!view.touches_border) return true;
  const Eigen::Vector3d center = 0.5 * (box.min + box.max);
  const double radius = 0.5 * box.Size().minCoeff();
  const Eigen::Vector3d c = view.camera.Center();
  if (!(view.camera.Depth(center) > radius)) return false;
  const auto d = FrustumCornerDirections(view.camera);
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d n = d[k].cross(d[(k + 1) % 4]).normalized();  // inside: n.(X - C) > 0
    if (!(n.dot(center - c) > radius * (1.0 + 1e-9))) return false;
  }
  return true;
}

void FillSummaryFromMesh(const TriangleMesh& mesh, ExactHullSummary* s) {
  s->num_vertices = mesh.vertices.size();
  s->num_faces = mesh.faces.size();
  s->volume = mesh.empty() ? 0.0 : mesh.SignedVolume();
  s->area = mesh.empty() ? 0.0 : mesh.SurfaceArea();
  s->open_edges = mesh.empty() ? 0 : mesh.CountNonManifoldOrBoundaryEdges();
  if (mesh.empty()) {
    if (s->status == ExactHullStatus::kOk) s->status = ExactHullStatus::kEmpty;
    if (s->message.empty()) s->message = "the viewing cones do not intersect inside the box: empty hull";
  } else if (s->open_edges > 0) {
    s->status = ExactHullStatus::kNotClosed;
    s->message = "hull mesh is not closed: " + std::to_string(s->open_edges) +
                 " boundary or non-manifold edges (degenerate configuration)";
  } else if (!(s->volume > 0.0)) {
    s->status = ExactHullStatus::kNotClosed;
    s->message = "hull mesh is closed but its volume is not positive (" + std::to_string(s->volume) + ")";
  } else {
    s->status = ExactHullStatus::kOk;
    if (s->message.empty()) s->message = "closed manifold hull";
  }
}

}  // namespace hull_detail

TriangleMesh ComputeExactVisualHull(const std::vector<ViewPolygons>& views, const AxisBox& box,
                                    const ExactHullOptions& options, ExactHullSummary* summary) {
  std::string why;
  Require(options.Check(&why), "exact hull options: ", why);
  Require(box.IsValid(&why), "exact hull bounding box: ", why);
  Require(!views.empty(), "exact hull: no views");
  for (std::size_t i = 0; i < views.size(); ++i)
    Require(views[i].camera.IsValid(&why), "exact hull: view " + std::to_string(i) + ": ", why);
  ExactHullSummary local;
  ExactHullSummary* s = summary ? summary : &local;
  *s = ExactHullSummary();
  s->algorithm = options.algorithm;
  for (const ViewPolygons& v : views) s->polygon_edges += v.NumEdges();
  // An empty region (no polygon, not inverted) means an empty silhouette: empty hull.
  for (std::size_t i = 0; i < views.size(); ++i) {
    if (views[i].polygons.empty() && !views[i].inverted) {
      s->status = ExactHullStatus::kEmpty;
      s->message = "view " + std::to_string(i) + " has an empty silhouette: the hull is empty";
      return {};
    }
  }
  if (options.algorithm == ExactHullAlgorithm::kCorefinement)
    return ComputeExactVisualHullCorefinement(views, box, options.order_by_area, s, options.progress);
  if (options.algorithm == ExactHullAlgorithm::kViewingEdges)
    return ComputeExactVisualHullViewingEdges(views, box, options, s);
  TriangleMesh mesh = ComputeExactVisualHullFaces(views, box, options, s);
  if (s->status != ExactHullStatus::kNotClosed || !options.fallback_to_corefinement) return mesh;
  // The per-face algorithm can leave open edges on degenerate input (docs/exact-hull.md).
  const std::string why_fallback = s->message;
  const double faces_ms = s->time_ms;
  const std::size_t open = s->open_edges;
  ExactHullSummary slow;
  slow.polygon_edges = s->polygon_edges;
  slow.algorithm = ExactHullAlgorithm::kCorefinement;
  mesh = ComputeExactVisualHullCorefinement(views, box, options.order_by_area, &slow, options.progress);
  slow.time_ms += faces_ms;
  if (slow.status == ExactHullStatus::kOk) slow.status = ExactHullStatus::kOkAfterFallback;
  slow.message = "the per-face mesh had " + std::to_string(open) + " open edges (" + why_fallback +
                 "); this mesh is the corefinement's: " + slow.message;
  *s = slow;
  return mesh;
}

}  // namespace fvg
