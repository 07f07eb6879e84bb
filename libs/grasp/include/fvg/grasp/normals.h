#pragma once
// Surface normals of sampled points with PCL (pcl::NormalEstimation: PCA of the neighbourhood),
// oriented outward (stage 7). PCL stays inside one .cpp; this interface is plain Eigen.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

namespace fvg {

struct NormalEstimationOptions {
  int k_neighbors = 12;  // neighbourhood by k nearest (used when radius <= 0), includes the point
  double radius = 0.0;   // metres; > 0 selects a radius neighbourhood instead of k nearest
  bool Check(std::string* why = nullptr) const;
};

// PCL-style estimator: SetInput once per surface, then all normals or just some (the planner
// needs only its candidate contacts, so it asks for a few dozen per snapshot).
class SurfaceNormalEstimator {
 public:
  explicit SurfaceNormalEstimator(const NormalEstimationOptions& options = {});
  ~SurfaceNormalEstimator();
  SurfaceNormalEstimator(SurfaceNormalEstimator&&) noexcept;
  SurfaceNormalEstimator& operator=(SurfaceNormalEstimator&&) noexcept;

  // `points` and, for each, a direction that points outward (the grid direction of a
  // reconstruction sample, or p - centre); each normal is flipped to agree with it.
  void SetInput(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& outward);
  std::size_t size() const;
  // Unit outward normal of input point `index`; `outward[index]` (normalised) when the
  // neighbourhood is degenerate (fewer than 3 neighbours or a zero-variance fit). Optionally the
  // neighbourhood it was fitted to (input indices) and the squared distance that bounds it (the
  // k-th neighbour's, or the radius'): the normal stays what it is while those points stay and
  // no other point comes closer.
  Eigen::Vector3d Normal(int index, std::vector<int>* neighbourhood = nullptr, double* bound2 = nullptr) const;
  // Every normal (pcl::NormalEstimation over the whole cloud).
  std::vector<Eigen::Vector3d> ComputeAll() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The k nearest other points of every point (kd-tree; fewer when the cloud is smaller).
std::vector<std::vector<int>> NearestNeighbors(const std::vector<Eigen::Vector3d>& points, int k);

// Convenience for a whole cloud.
std::vector<Eigen::Vector3d> EstimateOutwardNormals(const std::vector<Eigen::Vector3d>& points,
                                                    const std::vector<Eigen::Vector3d>& outward,
                                                    const NormalEstimationOptions& options = {});

}  // namespace fvg
