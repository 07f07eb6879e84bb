// The only file of fvg_grasp that includes PCL (compile cost; docs/architecture.md, "Build cost").
#include <pcl/features/normal_3d.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <cmath>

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

struct SurfaceNormalEstimator::Impl {
  NormalEstimationOptions options;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud{new pcl::PointCloud<pcl::PointXYZ>};
  pcl::KdTreeFLANN<pcl::PointXYZ>::Ptr tree{new pcl::KdTreeFLANN<pcl::PointXYZ>};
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
  if (!points.empty()) impl_->tree->setInputCloud(impl_->cloud);
}

std::size_t SurfaceNormalEstimator::size() const { return impl_->outward.size(); }

Eigen::Vector3d SurfaceNormalEstimator::Normal(int index, std::vector<int>* neighbourhood, double* bound2) const {
  Require(index >= 0 && static_cast<std::size_t>(index) < size(), "SurfaceNormalEstimator: index out of range");
  std::vector<int> neighbours;
  std::vector<float> distances;
  const pcl::PointXYZ& query = (*impl_->cloud)[index];
  if (impl_->options.radius > 0.0) {
    impl_->tree->radiusSearch(query, impl_->options.radius, neighbours, distances);
    if (bound2) *bound2 = impl_->options.radius * impl_->options.radius;
  } else {
    impl_->tree->nearestKSearch(query, impl_->options.k_neighbors, neighbours, distances);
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
