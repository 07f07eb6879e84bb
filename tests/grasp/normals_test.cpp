#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "fvg/grasp/normals.h"
#include "fvg/grasp/synthetic.h"

namespace fvg {
namespace {

struct AngleStats {
  double mean = 0, max = 0;
};

AngleStats CompareWithAnalytic(const AnalyticShape& shape, int grid_resolution, const NormalEstimationOptions& options) {
  const SurfaceSnapshot s = SampleShapeSnapshot(shape, MakeSphereGridTopology(grid_resolution));
  std::vector<Eigen::Vector3d> outward;
  for (const auto& p : s.positions) outward.push_back(p - shape.center);
  const auto normals = EstimateOutwardNormals(s.positions, outward, options);
  AngleStats stats;
  for (std::size_t i = 0; i < normals.size(); ++i) {
    const Eigen::Vector3d truth = shape.Normal(s.positions[i]);
    EXPECT_GT(normals[i].dot(outward[i]), 0.0) << "normal " << i << " points inward";
    const double angle = std::atan2(normals[i].cross(truth).norm(), normals[i].dot(truth)) * 180.0 / M_PI;
    stats.mean += angle;
    stats.max = std::max(stats.max, angle);
  }
  stats.mean /= normals.size();
  return stats;
}

// A plane fit over a neighbourhood of angular radius theta on a sphere has no bias by symmetry;
// the error comes from the grid's irregularity only, a fraction of the spacing (about 3.5 deg at N = 16).
TEST(NormalsTest, SphereNormalsMatchTheRadialDirection) {
  NormalEstimationOptions k_options;
  k_options.k_neighbors = 12;
  const AngleStats k = CompareWithAnalytic(AnalyticShape::Sphere(Eigen::Vector3d(0.1, 0, 0.05), 0.05), 16, k_options);
  EXPECT_LT(k.mean, 1.0);
  EXPECT_LT(k.max, 3.0);
  NormalEstimationOptions r_options;
  r_options.radius = 0.012;  // about two grid spacings of a 5 cm sphere at N = 16
  const AngleStats r = CompareWithAnalytic(AnalyticShape::Sphere(Eigen::Vector3d(0.1, 0, 0.05), 0.05), 16, r_options);
  EXPECT_LT(r.mean, 1.0);
  EXPECT_LT(r.max, 3.0);
}

// On an ellipsoid the plane fit is biased by curvature changes across the neighbourhood; with
// semi-axes 6/4/3 cm and neighbourhoods of ~1 cm the bias stays within a few degrees.
TEST(NormalsTest, EllipsoidNormalsMatchTheGradient) {
  NormalEstimationOptions options;
  options.k_neighbors = 12;
  const AngleStats stats =
      CompareWithAnalytic(AnalyticShape::Ellipsoid(Eigen::Vector3d(0, 0.02, 0.03), Eigen::Vector3d(0.06, 0.04, 0.03)), 20, options);
  EXPECT_LT(stats.mean, 2.0);
  EXPECT_LT(stats.max, 8.0);
}

TEST(NormalsTest, SingleQueriesAgreeWithTheWholeCloud) {
  const AnalyticShape shape = AnalyticShape::Ellipsoid(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.06, 0.04, 0.03));
  const SurfaceSnapshot s = SampleShapeSnapshot(shape, MakeSphereGridTopology(10));
  SurfaceNormalEstimator estimator;
  estimator.SetInput(s.positions, s.topology->directions);
  const auto all = estimator.ComputeAll();
  for (int i = 0; i < static_cast<int>(all.size()); i += 37) EXPECT_GT(estimator.Normal(i).dot(all[i]), 0.9999);
}

// The neighbourhood a single query fits to is the exact k nearest (or every point within the
// radius) by brute force over the cloud, in float as PCL's kd-tree measures it, nearest first
// (ties by index): random clouds, a sampled surface, a flat one, duplicates, k above the count.
std::vector<std::pair<float, int>> BruteForce(const std::vector<Eigen::Vector3d>& points, int query) {
  std::vector<std::pair<float, int>> all;
  const Eigen::Vector3f q = points[query].cast<float>();
  for (int j = 0; j < static_cast<int>(points.size()); ++j) {
    const Eigen::Vector3f p = points[j].cast<float>();
    float d2 = 0.0f, diff = q.x() - p.x();
    d2 += diff * diff;
    diff = q.y() - p.y();
    d2 += diff * diff;
    diff = q.z() - p.z();
    d2 += diff * diff;
    all.emplace_back(d2, j);
  }
  std::sort(all.begin(), all.end());
  return all;
}

void ExpectExactNeighbourhoods(const std::vector<Eigen::Vector3d>& points, const NormalEstimationOptions& options,
                               const std::string& what) {
  SurfaceNormalEstimator estimator(options);
  estimator.SetInput(points, points);
  for (int i = 0; i < static_cast<int>(points.size()); i += 1 + static_cast<int>(points.size()) / 97) {
    std::vector<int> neighbourhood;
    double bound2 = -1.0;
    estimator.Normal(i, &neighbourhood, &bound2);
    const auto all = BruteForce(points, i);
    std::vector<int> expected;
    if (options.radius > 0.0) {
      const float radius2 = static_cast<float>(options.radius * options.radius);
      for (const auto& e : all)
        if (e.first < radius2) expected.push_back(e.second);
    } else {
      const int k = std::min<int>(options.k_neighbors, static_cast<int>(all.size()));
      for (int j = 0; j < k; ++j) expected.push_back(all[j].second);
      EXPECT_EQ(bound2, static_cast<double>(all[k - 1].first)) << what << ", point " << i;
    }
    ASSERT_EQ(neighbourhood, expected) << what << ", point " << i;
  }
}

TEST(NormalsTest, SingleQueriesFitTheExactNeighbourhood) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  std::vector<Eigen::Vector3d> cloud;
  for (int i = 0; i < 3000; ++i) cloud.emplace_back(u(rng), u(rng), 0.2 * u(rng));
  std::vector<Eigen::Vector3d> clustered = cloud;  // most points in one corner, a few far away
  for (auto& p : clustered) p = 0.01 * p;
  clustered.emplace_back(0.3, -0.2, 0.1);
  clustered.emplace_back(-0.4, 0.0, 0.0);
  std::vector<Eigen::Vector3d> flat;  // z = 0 exactly, on a lattice: many equal distances
  for (int x = 0; x < 40; ++x)
    for (int y = 0; y < 30; ++y) flat.emplace_back(0.002 * x, 0.002 * y, 0.0);
  std::vector<Eigen::Vector3d> duplicates(40, Eigen::Vector3d(0.01, 0.02, 0.03));
  for (int i = 0; i < 40; ++i) duplicates.emplace_back(u(rng), u(rng), u(rng));
  const auto surface = SampleShapeSnapshot(AnalyticShape::Ellipsoid(Eigen::Vector3d(0.01, 0, 0.03),
                                                                    Eigen::Vector3d(0.06, 0.04, 0.03)),
                                           MakeSphereGridTopology(20)).positions;
  const std::vector<Eigen::Vector3d> few = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.01, 0, 0),
                                            Eigen::Vector3d(0, 0.02, 0), Eigen::Vector3d(0, 0, 0.03)};
  std::vector<std::pair<NormalEstimationOptions, std::string>> modes;
  for (int k : {3, 12, 30}) {
    NormalEstimationOptions by_k;
    by_k.k_neighbors = k;
    modes.emplace_back(by_k, "k " + std::to_string(k));
  }
  for (double radius : {0.003, 0.0041, 0.012}) {
    NormalEstimationOptions by_radius;
    by_radius.radius = radius;
    modes.emplace_back(by_radius, "radius " + std::to_string(radius));
  }
  const std::vector<std::pair<const std::vector<Eigen::Vector3d>*, std::string>> clouds = {
      {&cloud, "random cloud"}, {&clustered, "clustered cloud"}, {&flat, "flat lattice"},
      {&duplicates, "duplicates"}, {&surface, "ellipsoid surface"}, {&few, "four points"}};
  for (const auto& [options, mode] : modes)
    for (const auto& [points, name] : clouds) ExpectExactNeighbourhoods(*points, options, mode + ", " + name);
}

}  // namespace
}  // namespace fvg
