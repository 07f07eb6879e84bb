#include <gtest/gtest.h>

#include <cmath>

#include "fvg/core/error.h"
#include "fvg/grasp/ground_truth.h"

namespace fvg {
namespace {

// Three contacts 120 deg apart on the equator of a sphere of radius 0.05 (radial normals), scored
// against concentric true spheres: the gaps are the radius differences.
Grasp EquatorGrasp(double radius) {
  Grasp g;
  for (double a : {0.0, 120.0, 240.0}) {
    GraspContact c;
    c.normal = Eigen::Vector3d(std::cos(a * M_PI / 180), std::sin(a * M_PI / 180), 0.0);
    c.position = radius * c.normal;
    g.contacts.push_back(c);
  }
  return g;
}

TrueSurfaceQuery Sphere(double radius) {
  return [radius](const Eigen::Vector3d& p) {
    TrueSurfacePoint q;
    q.normal = p.normalized();
    q.point = radius * q.normal;
    return q;
  };
}

TEST(GroundTruthTest, GapsToConcentricSpheres) {
  WrenchQualityOptions wrench;
  wrench.torque_scale = 0.05;
  const Grasp g = EquatorGrasp(0.05);
  // The object 2 mm inside the planned surface: every fingertip 2 mm out, not on air (3 mm).
  const GroundTruthScore near = ScoreGraspOnGroundTruth(g, Sphere(0.048), Eigen::Vector3d::Zero(), wrench);
  ASSERT_EQ(near.contacts.size(), 3u);
  for (const auto& c : near.contacts) {
    EXPECT_NEAR(c.gap, 0.002, 1e-12);
    EXPECT_NEAR(c.signed_gap, 0.002, 1e-12);
    EXPECT_NEAR(c.normal_error_deg, 0.0, 1e-9);
    EXPECT_FALSE(c.on_air);
  }
  EXPECT_NEAR(near.max_gap, 0.002, 1e-12);
  EXPECT_EQ(near.contacts_on_air, 0);
  EXPECT_TRUE(near.Holds());
  // epsilon there: the true points and normals, the given origin and scale.
  std::vector<Eigen::Vector3d> p, n;
  for (const auto& c : near.contacts) { p.push_back(c.point); n.push_back(c.normal); }
  EXPECT_EQ(near.wrench.epsilon_l1, EvaluateWrenchQuality(p, n, Eigen::Vector3d::Zero(), wrench).epsilon_l1);
  EXPECT_NEAR(near.geometry.eegi_deg, 0.0, 1e-9);

  // 4 mm out: on air.
  const GroundTruthScore far = ScoreGraspOnGroundTruth(g, Sphere(0.046), Eigen::Vector3d::Zero(), wrench);
  EXPECT_EQ(far.contacts_on_air, 3);
  EXPECT_FALSE(far.Holds());
  EXPECT_TRUE(far.wrench.force_closure);  // the grasp itself would hold, had the fingers reached

  // The planned surface inside the object: negative gaps, never on air.
  const GroundTruthScore inside = ScoreGraspOnGroundTruth(g, Sphere(0.054), Eigen::Vector3d::Zero(), wrench);
  for (const auto& c : inside.contacts) EXPECT_NEAR(c.signed_gap, -0.004, 1e-12);
  EXPECT_EQ(inside.contacts_on_air, 0);

  // A torque scale is required (one length per object), as for the reconstruction's epsilon.
  EXPECT_THROW(ScoreGraspOnGroundTruth(g, Sphere(0.048), Eigen::Vector3d::Zero(), WrenchQualityOptions{}), Error);
}

}  // namespace
}  // namespace fvg
