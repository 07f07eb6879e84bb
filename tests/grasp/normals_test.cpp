#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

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

}  // namespace
}  // namespace fvg
