// The only translation unit of libs/eval with CGAL's AABB tree and kd-tree.
#include "fvg/eval/metrics.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Orthogonal_k_neighbor_search.h>
#include <CGAL/Search_traits_3.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <random>

#include "fvg/core/error.h"
#include "fvg/core/limits.h"

namespace fvg {
namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = K::Point_3;
using Triangle3 = K::Triangle_3;
using TriIterator = std::vector<Triangle3>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<K, TriIterator>;
using AabbTraits = CGAL::AABB_traits<K, Primitive>;
using Tree = CGAL::AABB_tree<AabbTraits>;
using Mesh = CGAL::Surface_mesh<Point3>;
using SideOf = CGAL::Side_of_triangle_mesh<Mesh, K>;

Point3 P(const Eigen::Vector3d& v) { return Point3(v.x(), v.y(), v.z()); }
Eigen::Vector3d E(const Point3& p) { return Eigen::Vector3d(p.x(), p.y(), p.z()); }
}  // namespace

DistanceStats ComputeDistanceStats(std::vector<double> d) {
  DistanceStats s;
  s.count = d.size();
  if (d.empty()) return s;
  std::sort(d.begin(), d.end());
  double sum = 0.0, sq = 0.0;
  for (double x : d) {
    sum += x;
    sq += x * x;
  }
  s.mean = sum / d.size();
  s.rms = std::sqrt(sq / d.size());
  auto quantile = [&](double q) {
    const double pos = q * (d.size() - 1);
    const std::size_t i = static_cast<std::size_t>(pos);
    const double f = pos - i;
    return i + 1 < d.size() ? d[i] * (1 - f) + d[i + 1] * f : d[i];
  };
  s.median = quantile(0.5);
  s.p95 = quantile(0.95);
  s.max = d.back();
  return s;
}

void SampleSurface(const TriangleMesh& mesh, std::size_t count, unsigned seed, std::vector<Eigen::Vector3d>* points,
                   std::vector<Eigen::Vector3d>* normals) {
  Require(!mesh.empty(), "SampleSurface: empty mesh");
  std::vector<double> cumulative;
  cumulative.reserve(mesh.faces.size());
  double total = 0.0;
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d& a = mesh.vertices[f[0]];
    total += 0.5 * (mesh.vertices[f[1]] - a).cross(mesh.vertices[f[2]] - a).norm();
    cumulative.push_back(total);
  }
  Require(total > 0.0, "SampleSurface: mesh has zero area");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  points->clear();
  if (normals) normals->clear();
  for (std::size_t i = 0; i < count; ++i) {
    const double r = u(rng) * total;
    const std::size_t fi = std::min<std::size_t>(
        std::lower_bound(cumulative.begin(), cumulative.end(), r) - cumulative.begin(), mesh.faces.size() - 1);
    const auto& f = mesh.faces[fi];
    double s = u(rng), t = u(rng);
    if (s + t > 1.0) {
      s = 1.0 - s;
      t = 1.0 - t;
    }
    const Eigen::Vector3d& a = mesh.vertices[f[0]];
    const Eigen::Vector3d& b = mesh.vertices[f[1]];
    const Eigen::Vector3d& c = mesh.vertices[f[2]];
    points->push_back(a + s * (b - a) + t * (c - a));
    if (normals) normals->push_back((b - a).cross(c - a).normalized());
  }
}

double OnHullFraction(const TriangleMesh& mesh, const VisualHullTest& hull, int samples) {
  if (mesh.empty() || samples <= 0) return 0.0;
  std::vector<Eigen::Vector3d> points, normals;
  SampleSurface(mesh, static_cast<std::size_t>(samples), 12345, &points, &normals);
  int on = 0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const Eigen::Vector3d& X = points[k];
    // One pixel: the footprint of the finest view whose image holds the point.
    double px = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < hull.NumViews(); ++j) {
      const Camera& cam = hull.camera(j);
      const auto q = cam.ProjectWorld(X);
      if (!q || !cam.intrinsics.InImage(*q)) continue;
      px = std::min(px, cam.Depth(X) / std::max(cam.intrinsics.fx, cam.intrinsics.fy));
    }
    if (!std::isfinite(px) || !normals[k].allFinite()) continue;
    on += hull.Contains(X - px * normals[k]) && !hull.Contains(X + px * normals[k]);
  }
  return static_cast<double>(on) / samples;
}

struct MeshDistance::Impl {
  std::vector<Triangle3> triangles;
  std::vector<Eigen::Vector3d> normals;
  Tree tree;
  Mesh mesh;
  bool closed = false;
  std::unique_ptr<SideOf> side;
};

MeshDistance::MeshDistance(const TriangleMesh& mesh) : impl_(std::make_unique<Impl>()) {
  Require(!mesh.empty(), "MeshDistance: empty mesh");
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d& a = mesh.vertices[f[0]];
    const Eigen::Vector3d& b = mesh.vertices[f[1]];
    const Eigen::Vector3d& c = mesh.vertices[f[2]];
    impl_->triangles.emplace_back(P(a), P(b), P(c));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    impl_->normals.push_back(n.norm() > 0 ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::Zero());
  }
  // Degenerate triangles are kept (indices must match faces); CGAL handles them in queries.
  impl_->tree.insert(impl_->triangles.begin(), impl_->triangles.end());
  impl_->tree.accelerate_distance_queries();
  impl_->closed = mesh.IsClosed();
  if (impl_->closed) {
    std::vector<Mesh::Vertex_index> vi;
    for (const auto& v : mesh.vertices) vi.push_back(impl_->mesh.add_vertex(P(v)));
    bool ok = true;
    for (const auto& f : mesh.faces)
      ok &= impl_->mesh.add_face(vi[f[0]], vi[f[1]], vi[f[2]]) != Mesh::null_face();
    if (ok)
      impl_->side = std::make_unique<SideOf>(impl_->mesh);
    else
      impl_->closed = false;
  }
}
MeshDistance::~MeshDistance() = default;

double MeshDistance::Distance(const Eigen::Vector3d& p) const { return std::sqrt(impl_->tree.squared_distance(P(p))); }

Eigen::Vector3d MeshDistance::ClosestPoint(const Eigen::Vector3d& p, int* face) const {
  const auto pp = impl_->tree.closest_point_and_primitive(P(p));
  if (face) *face = static_cast<int>(pp.second - impl_->triangles.begin());
  return E(pp.first);
}

Eigen::Vector3d MeshDistance::FaceNormal(int face) const { return impl_->normals.at(face); }

bool MeshDistance::closed() const { return impl_->closed; }

bool MeshDistance::Inside(const Eigen::Vector3d& p) const {
  Require(impl_->closed && impl_->side != nullptr, "MeshDistance::Inside: mesh is not closed");
  return (*impl_->side)(P(p)) != CGAL::ON_UNBOUNDED_SIDE;
}

struct PointDistance::Impl {
  using Traits = CGAL::Search_traits_3<K>;
  using Search = CGAL::Orthogonal_k_neighbor_search<Traits>;
  Search::Tree tree;
};

PointDistance::PointDistance(const std::vector<Eigen::Vector3d>& points) : impl_(std::make_unique<Impl>()) {
  Require(!points.empty(), "PointDistance: no points");
  for (const auto& p : points) impl_->tree.insert(P(p));
  impl_->tree.build();
}
PointDistance::~PointDistance() = default;

double PointDistance::Distance(const Eigen::Vector3d& p) const {
  Impl::Search search(impl_->tree, P(p), 1);
  return std::sqrt(search.begin()->second);
}

bool SurfaceComparisonOptions::Check(std::string* why) const {
  if (samples < 10 || iou_samples < 10) {
    if (why) *why = "samples and iou_samples must be >= 10";
    return false;
  }
  for (const double n : {static_cast<double>(samples), static_cast<double>(iou_samples)})
    if (!limits::kSamples.Allows(n)) {
      if (why) *why = "samples: " + limits::kSamples.Message(n);
      return false;
    }
  return true;
}

namespace {
void NormalErrors(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals,
                  const MeshDistance& truth, SurfaceComparison* c) {
  if (normals.size() != points.size() || points.empty()) return;
  std::vector<double> angles;
  for (std::size_t i = 0; i < points.size(); ++i) {
    int face = -1;
    truth.ClosestPoint(points[i], &face);
    const Eigen::Vector3d n = truth.FaceNormal(face);
    if (n.squaredNorm() == 0.0 || normals[i].squaredNorm() == 0.0) continue;
    angles.push_back(std::acos(std::clamp(n.dot(normals[i].normalized()), -1.0, 1.0)) * 180.0 / M_PI);
  }
  const DistanceStats s = ComputeDistanceStats(angles);
  c->normal_error_mean_deg = s.mean;
  c->normal_error_median_deg = s.median;
}

// Given c->result_to_truth_distances: samples the truth, measures the samples against the result
// (`to_result`: a MeshDistance or a PointDistance), and fills both statistics, Hausdorff and
// chamfer.
template <class ResultDistance>
void CompleteWithTruthSamples(const TriangleMesh& truth, const ResultDistance& to_result,
                              const SurfaceComparisonOptions& options, SurfaceComparison* c) {
  std::vector<Eigen::Vector3d> pts;
  SampleSurface(truth, options.samples, options.seed + 1, &pts, nullptr);
  std::vector<double> back;
  for (const auto& p : pts) back.push_back(to_result.Distance(p));
  c->result_to_truth = ComputeDistanceStats(c->result_to_truth_distances);
  c->truth_to_result = ComputeDistanceStats(back);
  c->truth_to_result_distances = std::move(back);
  c->hausdorff = std::max(c->result_to_truth.max, c->truth_to_result.max);
  c->chamfer = 0.5 * (c->result_to_truth.mean + c->truth_to_result.mean);
}
}  // namespace

SurfaceComparison CompareMeshes(const TriangleMesh& result, const TriangleMesh& truth,
                                const SurfaceComparisonOptions& options) {
  std::string why;
  Require(options.Check(&why), "surface comparison options: ", why);
  Require(!result.empty(), "CompareMeshes: the result mesh is empty");
  Require(!truth.empty(), "CompareMeshes: the ground-truth mesh is empty");
  SurfaceComparison c;
  const MeshDistance to_truth(truth), to_result(result);
  std::vector<Eigen::Vector3d> pts, nrm;
  SampleSurface(result, options.samples, options.seed, &pts, &nrm);
  for (const auto& p : pts) c.result_to_truth_distances.push_back(to_truth.Distance(p));
  NormalErrors(pts, nrm, to_truth, &c);
  CompleteWithTruthSamples(truth, to_result, options, &c);
  if (result.IsClosed() && truth.IsClosed()) {
    c.has_volume_iou = true;
    c.volume_iou = VolumeIoU(result, truth, options.iou_samples, options.seed + 2, &c.volume_iou_stderr);
  } else {
    c.message = result.IsClosed() ? "truth mesh not closed: no volume IoU" : "result not closed: no volume IoU";
  }
  return c;
}

SurfaceComparison ComparePoints(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals,
                                const TriangleMesh& truth, const SurfaceComparisonOptions& options) {
  std::string why;
  Require(options.Check(&why), "surface comparison options: ", why);
  Require(!points.empty(), "ComparePoints: no result points");
  Require(!truth.empty(), "ComparePoints: the ground-truth mesh is empty");
  SurfaceComparison c;
  const MeshDistance to_truth(truth);
  for (const auto& p : points) c.result_to_truth_distances.push_back(to_truth.Distance(p));
  NormalErrors(points, normals, to_truth, &c);
  const PointDistance to_result(points);
  CompleteWithTruthSamples(truth, to_result, options, &c);
  c.message = "point result: no volume IoU";
  return c;
}

double FScore(const std::vector<double>& result_to_truth, const std::vector<double>& truth_to_result, double tau,
              double* precision, double* recall) {
  Require(!result_to_truth.empty() && !truth_to_result.empty(), "FScore: no distances");
  Require(tau > 0, "FScore: tau must be > 0");
  auto within = [tau](const std::vector<double>& d) {
    return static_cast<double>(std::count_if(d.begin(), d.end(), [tau](double v) { return v <= tau; })) /
           static_cast<double>(d.size());
  };
  const double p = within(result_to_truth), r = within(truth_to_result);
  if (precision) *precision = p;
  if (recall) *recall = r;
  return p + r > 0 ? 2 * p * r / (p + r) : 0.0;
}

double VolumeIoU(const TriangleMesh& a, const TriangleMesh& b, std::size_t samples, unsigned seed,
                 double* standard_error) {
  Require(a.IsClosed() && b.IsClosed(), "VolumeIoU: both meshes must be closed");
  const MeshDistance da(a), db(b);
  const Eigen::Vector3d lo = a.BoundingMin().cwiseMin(b.BoundingMin());
  const Eigen::Vector3d hi = a.BoundingMax().cwiseMax(b.BoundingMax());
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::size_t both = 0, either = 0;
  for (std::size_t i = 0; i < samples; ++i) {
    const Eigen::Vector3d p = lo + Eigen::Vector3d(u(rng), u(rng), u(rng)).cwiseProduct(hi - lo);
    const bool ia = da.Inside(p), ib = db.Inside(p);
    both += ia && ib;
    either += ia || ib;
  }
  if (either == 0) {
    if (standard_error) *standard_error = 0.0;
    return 1.0;
  }
  const double iou = static_cast<double>(both) / either;
  if (standard_error) *standard_error = std::sqrt(iou * (1.0 - iou) / either);
  return iou;
}

DistanceStats PointsToMeshDistance(const std::vector<Eigen::Vector3d>& points, const TriangleMesh& mesh) {
  const MeshDistance d(mesh);
  std::vector<double> dist;
  dist.reserve(points.size());
  for (const auto& p : points) dist.push_back(d.Distance(p));
  return ComputeDistanceStats(dist);
}

cv::Mat RenderMeshMask(const TriangleMesh& mesh, const Camera& camera) {
  cv::Mat m(camera.intrinsics.height, camera.intrinsics.width, CV_8UC1, cv::Scalar(0));
  const int shift = 4;
  const double scale = 1 << shift;
  std::vector<cv::Point> tri(3);
  for (const auto& f : mesh.faces) {
    bool ok = true;
    for (int k = 0; k < 3 && ok; ++k) {
      const auto px = camera.ProjectWorld(mesh.vertices[f[k]]);
      if (!px || !px->allFinite() || px->cwiseAbs().maxCoeff() > 1e6) {
        ok = false;
        break;
      }
      // Pixel centres at integer coordinates: cv::fillConvexPoly fills pixel (x, y) when its
      // centre is inside (with sub-pixel `shift`).
      tri[k] = cv::Point(static_cast<int>(std::lround(px->x() * scale)), static_cast<int>(std::lround(px->y() * scale)));
    }
    if (ok) cv::fillConvexPoly(m, tri, cv::Scalar(255), cv::LINE_8, shift);
  }
  return m;
}

cv::Mat RenderPointsMask(const std::vector<Eigen::Vector3d>& points, const Camera& camera, double radius_m) {
  cv::Mat m(camera.intrinsics.height, camera.intrinsics.width, CV_8UC1, cv::Scalar(0));
  for (const auto& p : points) {
    const auto px = camera.ProjectWorld(p);
    if (!px) continue;
    const double r = std::max(0.5, camera.intrinsics.fx * radius_m / camera.Depth(p));
    cv::circle(m, cv::Point(static_cast<int>(std::lround(px->x() * 16)), static_cast<int>(std::lround(px->y() * 16))),
               static_cast<int>(std::lround(r * 16)), cv::Scalar(255), cv::FILLED, cv::LINE_8, 4);
  }
  return m;
}

double MaskIoU(const cv::Mat& a, const cv::Mat& b) {
  Require(a.size() == b.size(), "MaskIoU: masks of different sizes");
  const cv::Mat ba = a != 0, bb = b != 0;
  const double inter = cv::countNonZero(ba & bb), uni = cv::countNonZero(ba | bb);
  return uni == 0 ? 1.0 : inter / uni;
}

}  // namespace fvg
