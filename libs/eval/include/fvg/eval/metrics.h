#pragma once
// Accuracy measures (docs/evaluation.md): surface distances between a
// result and a ground-truth mesh from dense uniform sampling of both with a CGAL AABB tree,
// volume IoU of closed meshes (Monte-Carlo with CGAL::Side_of_triangle_mesh), normal angular
// error, silhouette IoU of re-projected results, and distances of points to a mesh.
//
// Note on visual hulls: a visual hull contains the object, so the result-to-truth distances of a
// hull (and of the sphere methods, which sample the hull's surface) measure how far the hull
// bulges out where no view carves (concavities, between views), not noise; they are one-sided in
// a known direction (hull outside truth). Truth-to-result distances are small unless
// silhouettes are wrong.
#include <Eigen/Core>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "fvg/core/camera.h"
#include "fvg/io/mesh_io.h"
#include "fvg/recon/visual_hull_test.h"

namespace fvg {

struct DistanceStats {
  std::size_t count = 0;
  double mean = 0.0, median = 0.0, p95 = 0.0, max = 0.0, rms = 0.0;
};
DistanceStats ComputeDistanceStats(std::vector<double> distances);

// Area-uniform random samples of a triangle mesh, with the unit normals of their triangles.
// Throws fvg::Error for an empty mesh.
void SampleSurface(const TriangleMesh& mesh, std::size_t count, unsigned seed, std::vector<Eigen::Vector3d>* points,
                   std::vector<Eigen::Vector3d>* normals = nullptr);

// How well a mesh follows the visual hull's boundary: `samples` area samples of the mesh
// (SampleSurface, fixed seed), each counted "on the hull" when the point one pixel inward along
// its face's normal is inside the hull and the point one pixel outward is outside (the pixel:
// the footprint at that point of the finest view whose image holds it, depth / f). Returns the
// fraction (0 for an empty mesh).
double OnHullFraction(const TriangleMesh& mesh, const VisualHullTest& hull, int samples = 20000);

// Distance queries and inside tests on one mesh (CGAL AABB tree; pimpl).
class MeshDistance {
 public:
  explicit MeshDistance(const TriangleMesh& mesh);  // throws fvg::Error when empty
  ~MeshDistance();
  MeshDistance(const MeshDistance&) = delete;
  MeshDistance& operator=(const MeshDistance&) = delete;

  double Distance(const Eigen::Vector3d& p) const;
  Eigen::Vector3d ClosestPoint(const Eigen::Vector3d& p, int* face = nullptr) const;
  Eigen::Vector3d FaceNormal(int face) const;
  // Inside the closed mesh (ray parity via CGAL::Side_of_triangle_mesh). Throws fvg::Error
  // when the mesh is not closed.
  bool Inside(const Eigen::Vector3d& p) const;
  bool closed() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Nearest-neighbour distances to a point set (CGAL kd-tree; pimpl).
class PointDistance {
 public:
  explicit PointDistance(const std::vector<Eigen::Vector3d>& points);
  ~PointDistance();
  PointDistance(const PointDistance&) = delete;
  PointDistance& operator=(const PointDistance&) = delete;
  double Distance(const Eigen::Vector3d& p) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct SurfaceComparisonOptions {
  std::size_t samples = 20000;    // per side
  std::size_t iou_samples = 100000;
  unsigned seed = 1;
  bool Check(std::string* why = nullptr) const;
};

struct SurfaceComparison {
  DistanceStats result_to_truth;  // accuracy (one-sided for hulls: see the note above)
  DistanceStats truth_to_result;  // completeness
  double hausdorff = 0.0;         // max of both maxima
  double chamfer = 0.0;           // symmetric Chamfer: (mean r->t + mean t->r) / 2
  double normal_error_mean_deg = 0.0;    // angle between result normal and the closest truth
  double normal_error_median_deg = 0.0;  // triangle's normal (oriented; 180 = flipped)
  bool has_volume_iou = false;    // both closed
  double volume_iou = 0.0;
  double volume_iou_stderr = 0.0;
  std::vector<double> result_to_truth_distances;  // for plots
  std::vector<double> truth_to_result_distances;  // of the truth samples (F-score recall)
  std::string message;            // why something is missing (e.g. "result not closed: no IoU")
};

// A mesh result against a truth mesh. Throws fvg::Error when either is empty.
SurfaceComparison CompareMeshes(const TriangleMesh& result, const TriangleMesh& truth,
                                const SurfaceComparisonOptions& options = {});
// A point result (with optional normals, one per point) against a truth mesh: result points to
// truth surface, truth samples to the nearest result point. No IoU.
SurfaceComparison ComparePoints(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals,
                                const TriangleMesh& truth, const SurfaceComparisonOptions& options = {});

// F-score at distance tau (Knapitsch et al., Tanks and Temples): precision = fraction of
// result->truth distances <= tau, recall = fraction of truth->result distances <= tau,
// F = 2 P R / (P + R) (0 when both are 0). Throws fvg::Error for an empty list or tau <= 0.
double FScore(const std::vector<double>& result_to_truth, const std::vector<double>& truth_to_result, double tau,
              double* precision = nullptr, double* recall = nullptr);

// Monte-Carlo IoU of two closed meshes in the union of their bounding boxes.
double VolumeIoU(const TriangleMesh& a, const TriangleMesh& b, std::size_t samples, unsigned seed,
                 double* standard_error = nullptr);

// Distances from points to a mesh surface (e.g. sphere-method points to the exact hull).
DistanceStats PointsToMeshDistance(const std::vector<Eigen::Vector3d>& points, const TriangleMesh& mesh);

// Silhouettes of results seen by a camera (CV_8UC1 0/255, the camera's size): a mesh by filling
// its projected triangles (triangles reaching behind the camera are skipped); points as discs.
cv::Mat RenderMeshMask(const TriangleMesh& mesh, const Camera& camera);
cv::Mat RenderPointsMask(const std::vector<Eigen::Vector3d>& points, const Camera& camera, double radius_m);
// |a and b| / |a or b| of two masks of one size (non-zero = set); 1 when both are empty.
double MaskIoU(const cv::Mat& a, const cv::Mat& b);

}  // namespace fvg
