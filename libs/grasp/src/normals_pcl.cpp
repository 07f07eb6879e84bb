// The only file of fvg_grasp that includes PCL (compile cost; docs/architecture.md, "Build cost").
#include <pcl/features/normal_3d.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "fvg/core/error.h"
#include "fvg/grasp/normals.h"

namespace fvg {

bool NormalEstimationOptions::Check(std::string* why) const {
  if (radius <= 0.0 && k_neighbors < 3) {
    if (why) *why = "normal estimation needs k_neighbors >= 3 (or a positive radius)";
    return false;
  }
  if (!std::isfinite(radius)) {
    if (why) *why = "normal estimation radius must be finite";
    return false;
  }
  return true;
}

namespace {

// Exact k-nearest and radius neighbourhoods on a uniform grid (a counting sort, O(n) to build).
// The planner asks for a few hundred normals per snapshot of a cloud of thousands of points that
// changes with every snapshot; a kd-tree over all of it (pcl::KdTreeFLANN) took a quarter of the
// planner's instructions to build. Distances are computed as FLANN's L2_Simple<float> computes
// them (float, dx^2 + dy^2 + dz^2 in that order) and results sorted by (distance, index), so the
// neighbourhoods are the kd-tree's but for the order of exactly equal distances.
class NeighbourGrid {
 public:
  void Build(const pcl::PointCloud<pcl::PointXYZ>& cloud) {
    cloud_ = &cloud;
    const int n = static_cast<int>(cloud.size());
    order_.clear();
    start_.clear();
    if (n == 0) return;
    Eigen::Vector3d lo = Point(0), hi = lo;
    for (int i = 1; i < n; ++i) lo = lo.cwiseMin(Point(i)), hi = hi.cwiseMax(Point(i));
    origin_ = lo;
    // About two cells per point: a surface crosses few of them, so each holds some tens of
    // points and a k-nearest query (k ~ 12) ends after the 27 cells around its own. (With one
    // cell per two points a planner's query read ~400 points.)
    const Eigen::Vector3d extent = hi - lo;
    const double target = std::max(1.0, 2.0 * n);
    cell_ = extent.maxCoeff() > 0.0 ? extent.maxCoeff() : 1.0;
    auto cells_for = [&](double cell) { return (extent.array() / cell + 1.0).floor().prod(); };
    if (extent.maxCoeff() > 0.0)
      while (cells_for(cell_ / 1.25) <= target) cell_ /= 1.25;
    for (int d = 0; d < 3; ++d) size_[d] = static_cast<int>(extent[d] / cell_) + 1;
    start_.assign(static_cast<std::size_t>(size_[0]) * size_[1] * size_[2] + 1, 0);
    std::vector<int> cell_of(n);
    for (int i = 0; i < n; ++i) ++start_[(cell_of[i] = CellIndex(CellOf(Point(i)))) + 1];
    for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    order_.resize(n);
    for (int i = 0; i < n; ++i) order_[fill[cell_of[i]]++] = i;
  }

  // The min(k, n) nearest points of cloud[query], itself included, nearest first.
  void Nearest(int query, int k, std::vector<int>* ids, std::vector<float>* d2) const {
    std::vector<std::pair<float, int>> best;
    k = std::min<int>(k, static_cast<int>(order_.size()));
    if (k <= 0) return Output(best, ids, d2);
    const Eigen::Vector3d q = Point(query);
    const Eigen::Vector3i c = CellOf(q);
    const int largest = std::max({size_[0], size_[1], size_[2]});
    for (int r = 0; r <= largest; ++r) {
      VisitShell(c, r, [&](int j) {
        const std::pair<float, int> e(Distance2(query, j), j);
        if (static_cast<int>(best.size()) < k) {
          best.push_back(e);
          std::push_heap(best.begin(), best.end());
        } else if (e < best.front()) {
          std::pop_heap(best.begin(), best.end());
          best.back() = e;
          std::push_heap(best.begin(), best.end());
        }
      });
      // Points not visited yet lie outside the cells within r of c: at least `margin` away.
      double margin = std::numeric_limits<double>::infinity();
      for (int d = 0; d < 3; ++d) {
        if (c[d] - r > 0) margin = std::min(margin, q[d] - (origin_[d] + (c[d] - r) * cell_));
        if (c[d] + r < size_[d] - 1) margin = std::min(margin, origin_[d] + (c[d] + r + 1) * cell_ - q[d]);
      }
      if (!std::isfinite(margin)) break;  // every cell visited
      // Strictly nearer than any unvisited point, with room for float rounding of the distances.
      if (static_cast<int>(best.size()) == k && best.front().first < margin * margin * (1.0 - 1e-5)) break;
    }
    std::sort(best.begin(), best.end());
    Output(best, ids, d2);
  }

  // Every point with a squared distance below radius2 (FLANN's test), nearest first.
  void Within(int query, float radius2, std::vector<int>* ids, std::vector<float>* d2) const {
    std::vector<std::pair<float, int>> best;
    if (order_.empty() || !(radius2 > 0.0f)) return Output(best, ids, d2);
    const Eigen::Vector3d q = Point(query);
    const double reach = std::sqrt(static_cast<double>(radius2)) * (1.0 + 1e-5);
    const Eigen::Vector3i lo = CellOf((q.array() - reach).matrix()), hi = CellOf((q.array() + reach).matrix());
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int x = lo.x(); x <= hi.x(); ++x) {
          const int cell = CellIndex(Eigen::Vector3i(x, y, z));
          for (int k = start_[cell]; k < start_[cell + 1]; ++k) {
            const int j = order_[k];
            const float e = Distance2(query, j);
            if (e < radius2) best.emplace_back(e, j);
          }
        }
    std::sort(best.begin(), best.end());
    Output(best, ids, d2);
  }

 private:
  Eigen::Vector3d Point(int i) const {
    const pcl::PointXYZ& p = (*cloud_)[i];
    return Eigen::Vector3d(p.x, p.y, p.z);
  }
  float Distance2(int a, int b) const {
    const pcl::PointXYZ &p = (*cloud_)[a], &q = (*cloud_)[b];
    float result = 0.0f, diff = p.x - q.x;
    result += diff * diff;
    diff = p.y - q.y;
    result += diff * diff;
    diff = p.z - q.z;
    result += diff * diff;
    return result;
  }
  Eigen::Vector3i CellOf(const Eigen::Vector3d& p) const {
    Eigen::Vector3i c;
    for (int d = 0; d < 3; ++d)
      c[d] = std::clamp(static_cast<int>(std::floor((p[d] - origin_[d]) / cell_)), 0, size_[d] - 1);
    return c;
  }
  int CellIndex(const Eigen::Vector3i& c) const { return (c.z() * size_[1] + c.y()) * size_[0] + c.x(); }
  // Calls visit(j) for the points of the cells at Chebyshev distance r from c.
  template <typename Visit>
  void VisitShell(const Eigen::Vector3i& c, int r, Visit&& visit) const {
    const Eigen::Vector3i lo = (c.array() - r).cwiseMax(0).matrix();
    const Eigen::Array3i last(size_[0] - 1, size_[1] - 1, size_[2] - 1);
    const Eigen::Vector3i hi = (c.array() + r).cwiseMin(last).matrix();
    auto cell = [&](int x, int y, int z) {
      const int id = CellIndex(Eigen::Vector3i(x, y, z));
      for (int k = start_[id]; k < start_[id + 1]; ++k) visit(order_[k]);
    };
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y) {
        if (std::abs(z - c.z()) == r || std::abs(y - c.y()) == r) {
          for (int x = lo.x(); x <= hi.x(); ++x) cell(x, y, z);
        } else {  // inside the shell's faces in y and z: only its two x ends
          if (c.x() - r >= 0) cell(c.x() - r, y, z);
          if (r > 0 && c.x() + r < size_[0]) cell(c.x() + r, y, z);
        }
      }
  }
  static void Output(const std::vector<std::pair<float, int>>& best, std::vector<int>* ids, std::vector<float>* d2) {
    ids->resize(best.size());
    d2->resize(best.size());
    for (std::size_t i = 0; i < best.size(); ++i) (*ids)[i] = best[i].second, (*d2)[i] = best[i].first;
  }

  const pcl::PointCloud<pcl::PointXYZ>* cloud_ = nullptr;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double cell_ = 1.0;
  int size_[3] = {0, 0, 0};
  std::vector<int> start_;  // per cell, into order_ (cells + 1)
  std::vector<int> order_;  // point indices ordered by cell
};

}  // namespace

struct SurfaceNormalEstimator::Impl {
  NormalEstimationOptions options;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud{new pcl::PointCloud<pcl::PointXYZ>};
  NeighbourGrid grid;  // single queries (Normal); ComputeAll uses PCL's own search
  std::vector<Eigen::Vector3d> outward;

  Eigen::Vector3d Orient(const Eigen::Vector3d& normal, int index) const {
    const Eigen::Vector3d& ref = outward[index];
    if (!normal.allFinite() || normal.norm() < 0.5) return ref.normalized();
    const Eigen::Vector3d unit = normal.normalized();
    return unit.dot(ref) < 0 ? Eigen::Vector3d(-unit) : unit;
  }
};

SurfaceNormalEstimator::SurfaceNormalEstimator(const NormalEstimationOptions& options) : impl_(new Impl) {
  std::string why;
  Require(options.Check(&why), why);
  impl_->options = options;
}
SurfaceNormalEstimator::~SurfaceNormalEstimator() = default;
SurfaceNormalEstimator::SurfaceNormalEstimator(SurfaceNormalEstimator&&) noexcept = default;
SurfaceNormalEstimator& SurfaceNormalEstimator::operator=(SurfaceNormalEstimator&&) noexcept = default;

void SurfaceNormalEstimator::SetInput(const std::vector<Eigen::Vector3d>& points,
                                      const std::vector<Eigen::Vector3d>& outward) {
  Require(points.size() == outward.size(), "SurfaceNormalEstimator: one outward direction per point");
  impl_->cloud->clear();
  impl_->cloud->reserve(points.size());
  for (const auto& p : points) impl_->cloud->push_back(pcl::PointXYZ(float(p.x()), float(p.y()), float(p.z())));
  impl_->outward = outward;
  impl_->grid.Build(*impl_->cloud);
}

std::size_t SurfaceNormalEstimator::size() const { return impl_->outward.size(); }

Eigen::Vector3d SurfaceNormalEstimator::Normal(int index, std::vector<int>* neighbourhood, double* bound2) const {
  Require(index >= 0 && static_cast<std::size_t>(index) < size(), "SurfaceNormalEstimator: index out of range");
  std::vector<int> neighbours;
  std::vector<float> distances;
  if (impl_->options.radius > 0.0) {
    const auto radius2 = static_cast<float>(impl_->options.radius * impl_->options.radius);
    impl_->grid.Within(index, radius2, &neighbours, &distances);
    if (bound2) *bound2 = impl_->options.radius * impl_->options.radius;
  } else {
    impl_->grid.Nearest(index, impl_->options.k_neighbors, &neighbours, &distances);
    if (bound2) *bound2 = distances.empty() ? 0.0 : static_cast<double>(*std::max_element(distances.begin(), distances.end()));
  }
  if (neighbourhood) *neighbourhood = neighbours;
  if (neighbours.size() < 3) return impl_->outward[index].normalized();
  Eigen::Vector4f plane;
  float curvature = 0.0f;
  pcl::computePointNormal(*impl_->cloud, neighbours, plane, curvature);
  return impl_->Orient(plane.head<3>().cast<double>(), index);
}

std::vector<Eigen::Vector3d> SurfaceNormalEstimator::ComputeAll() const {
  std::vector<Eigen::Vector3d> normals(size());
  if (normals.empty()) return normals;
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> estimation;
  estimation.setInputCloud(impl_->cloud);
  estimation.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
  if (impl_->options.radius > 0.0) {
    estimation.setRadiusSearch(impl_->options.radius);
  } else {
    estimation.setKSearch(impl_->options.k_neighbors);
  }
  pcl::PointCloud<pcl::Normal> output;
  estimation.compute(output);
  for (std::size_t i = 0; i < normals.size(); ++i) {
    const auto& n = output[i];
    normals[i] = impl_->Orient(Eigen::Vector3d(n.normal_x, n.normal_y, n.normal_z), static_cast<int>(i));
  }
  return normals;
}

std::vector<std::vector<int>> NearestNeighbors(const std::vector<Eigen::Vector3d>& points, int k) {
  std::vector<std::vector<int>> out(points.size());
  if (points.size() < 2 || k < 1) return out;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& p : points) cloud->push_back(pcl::PointXYZ(float(p.x()), float(p.y()), float(p.z())));
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(cloud);
  std::vector<int> ids;
  std::vector<float> d2;
  const int want = std::min<int>(k + 1, static_cast<int>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) {
    tree.nearestKSearch((*cloud)[i], want, ids, d2);
    for (int id : ids)
      if (id != static_cast<int>(i) && static_cast<int>(out[i].size()) < k) out[i].push_back(id);
  }
  return out;
}

std::vector<Eigen::Vector3d> EstimateOutwardNormals(const std::vector<Eigen::Vector3d>& points,
                                                    const std::vector<Eigen::Vector3d>& outward,
                                                    const NormalEstimationOptions& options) {
  SurfaceNormalEstimator estimator(options);
  estimator.SetInput(points, outward);
  return estimator.ComputeAll();
}

}  // namespace fvg
