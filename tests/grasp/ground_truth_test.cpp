#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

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

// An axis-aligned box [-a, a]^3 as a true surface, with what a mesh query gives: the closest point,
// the normal of one face through it (the axis the query point is farthest out along; at an edge
// that face's normal can point well away from the query point) and the side.
TrueSurfaceQuery Box(double a) {
  return [a](const Eigen::Vector3d& p) {
    TrueSurfacePoint q;
    const Eigen::Vector3d excess = p.cwiseAbs() - Eigen::Vector3d::Constant(a);
    int axis = 0;
    excess.maxCoeff(&axis);
    if (excess.maxCoeff() < 0.0) {  // inside: the nearest face
      q.point = p;
      q.point[axis] = std::copysign(a, p[axis]);
      q.side = -1;
    } else {
      q.point = p.cwiseMax(-a).cwiseMin(a);
      q.side = 1;
    }
    q.normal = Eigen::Vector3d::Zero();
    q.normal[axis] = std::copysign(1.0, p[axis]);
    return q;
  };
}

GroundTruthOptions Pad(double radius) {
  GroundTruthOptions o;
  o.pad_radius = {radius};
  return o;
}

// A grasp of the given (position, planned normal) contacts.
Grasp GraspOf(std::initializer_list<std::pair<Eigen::Vector3d, Eigen::Vector3d>> contacts) {
  Grasp grasp;
  for (const auto& [position, normal] : contacts) {
    GraspContact gc;
    gc.position = position;
    gc.normal = normal;
    grasp.contacts.push_back(gc);
  }
  return grasp;
}

// A pad of radius r = 8 mm closing along -x past the edge x = y = a of a box, its centre line
// e = 3 mm beyond the face y = a and the planned contact g = 2 mm out of the face x = a. The pad
// touches the edge when (x_c - a)^2 + e^2 = r^2: x_c = a + sqrt(55) mm, a travel of
// g + r - sqrt(r^2 - e^2) = 2.5838 mm beyond the planned contact; the contact is the edge point
// and its normal (sqrt(55), 3, 0) / 8, asin(3/8) = 22.02 deg off the planned normal. The nearest
// point of the planned contact is the edge point too, but the face normal there is +y: 90 deg off.
TEST(GroundTruthPadTest, ClosesOnABoxEdgeAlongTheDirectionToThePadCentre) {
  const double a = 0.03, r = 0.008, e = 0.003, g = 0.002;
  const Eigen::Vector3d contact(a + g, a + e, 0.01), planned_normal(1, 0, 0);
  const GroundTruthContact c = CastPadOnTruth(contact, planned_normal, r, Box(a), Pad(r));
  ASSERT_EQ(c.cast, PadCast::kTouches);
  EXPECT_NEAR(c.signed_gap, 0.0025838015, 1e-6);
  EXPECT_NEAR(c.gap, c.signed_gap, 1e-15);
  EXPECT_LT((c.point - Eigen::Vector3d(a, a, 0.01)).norm(), 1e-9);
  EXPECT_LT((c.normal - Eigen::Vector3d(std::sqrt(55.0), 3.0, 0.0) / 8.0).norm(), 1e-4);
  EXPECT_NEAR(c.normal_error_deg, 22.0243, 1e-2);
  EXPECT_LT((c.pad_center - Eigen::Vector3d(a + std::sqrt(55.0) * 1e-3, a + e, 0.01)).norm(), 2e-6);
  EXPECT_FALSE(c.on_air);  // 2.58 mm < 3 mm

  // In a grasp the nearest-point model is kept beside it: the same point, the face's normal.
  const Grasp grasp = GraspOf({{contact, planned_normal},
                               {Eigen::Vector3d(-a - 0.001, 0.0, 0.0), Eigen::Vector3d(-1, 0, 0)},
                               {Eigen::Vector3d(0.0, -a - 0.001, 0.0), Eigen::Vector3d(0, -1, 0)}});
  WrenchQualityOptions wrench;
  wrench.torque_scale = 0.05;
  const GroundTruthScore score = ScoreGraspOnGroundTruth(grasp, Box(a), Eigen::Vector3d::Zero(), wrench, Pad(r));
  ASSERT_EQ(score.contacts.size(), 3u);
  const GroundTruthContact& edge = score.contacts[0];
  EXPECT_NEAR(edge.signed_gap, c.signed_gap, 1e-12);
  EXPECT_LT((edge.nearest_point - Eigen::Vector3d(a, a, 0.01)).norm(), 1e-12);
  EXPECT_LT((edge.nearest_normal - Eigen::Vector3d(0, 1, 0)).norm(), 1e-12);
  EXPECT_NEAR(edge.nearest_normal_error_deg, 90.0, 1e-9);
  EXPECT_NEAR(edge.nearest_gap, std::hypot(g, e), 1e-12);
  for (int f = 1; f < 3; ++f) EXPECT_NEAR(score.contacts[f].signed_gap, 0.001, 1e-6);
  EXPECT_NEAR(score.max_gap, c.signed_gap, 1e-12);
  EXPECT_NEAR(score.nearest.max_gap, std::hypot(g, e), 1e-12);
  EXPECT_EQ(score.contacts_on_air, 0);
  // epsilon of each model from its own points and normals.
  std::vector<Eigen::Vector3d> p, n;
  for (const auto& t : score.contacts) { p.push_back(t.point); n.push_back(t.normal); }
  EXPECT_EQ(score.wrench.epsilon_l1, EvaluateWrenchQuality(p, n, Eigen::Vector3d::Zero(), wrench).epsilon_l1);
  p.clear();
  n.clear();
  for (const auto& t : score.contacts) { p.push_back(t.nearest_point); n.push_back(t.nearest_normal); }
  EXPECT_EQ(score.nearest.wrench.epsilon_l1, EvaluateWrenchQuality(p, n, Eigen::Vector3d::Zero(), wrench).epsilon_l1);
}

// The box-edge contact above with two fingers on the opposite face, x = -a, at y = +-20 mm (all
// at z = 0; mu 0.5). At the nearest points the edge contact pushes along -y only: the opposite
// fingers' +x pushes f2 + f3 must be met by its friction, <= 0.5 f1, and its push f1 by their
// friction, <= 0.5 (f2 + f3), so no squeeze balances and the grasp is not force closure. The pad's
// contact pushes along -(sqrt 55, 3, 0)/8, whose y part needs friction 3/sqrt 55 = 0.40 (< 0.46,
// mu cos 22.5 deg, inside every 8-edge cone) of the x part: a squeeze with every force strictly
// inside its cone, and the grasp is force closure.
TEST(GroundTruthPadTest, AnEdgeContactHoldsWithThePadNotAtTheNearestPoint) {
  const double a = 0.03;
  const Grasp grasp = GraspOf({{Eigen::Vector3d(a + 0.002, a + 0.003, 0.0), Eigen::Vector3d(1, 0, 0)},
                               {Eigen::Vector3d(-a - 0.001, 0.02, 0.0), Eigen::Vector3d(-1, 0, 0)},
                               {Eigen::Vector3d(-a - 0.001, -0.02, 0.0), Eigen::Vector3d(-1, 0, 0)}});
  WrenchQualityOptions wrench;
  wrench.friction = 0.5;
  wrench.torque_scale = 0.05;
  const GroundTruthScore score = ScoreGraspOnGroundTruth(grasp, Box(a), Eigen::Vector3d::Zero(), wrench, Pad(0.008));
  EXPECT_FALSE(score.nearest.wrench.force_closure);
  EXPECT_TRUE(score.wrench.force_closure);
  EXPECT_GT(score.wrench.epsilon_l1, 0.0);
  EXPECT_TRUE(score.Holds());  // gaps 2.58, 1, 1 mm
}

// On a flat face, approached along its normal, the pad touches the nearest point of the planned
// contact after the planned contact's distance to the face: the two models agree.
TEST(GroundTruthPadTest, OnAFlatFaceEqualsTheNearestPoint) {
  const double a = 0.03;
  const Eigen::Vector3d contact(a + 0.0015, 0.004, -0.006);
  for (const double r : {0.0, 0.008}) {
    const GroundTruthContact c = CastPadOnTruth(contact, Eigen::Vector3d(1, 0, 0), r, Box(a), Pad(r));
    ASSERT_EQ(c.cast, PadCast::kTouches) << r;
    EXPECT_NEAR(c.signed_gap, 0.0015, 1e-6);
    EXPECT_LT((c.point - Eigen::Vector3d(a, 0.004, -0.006)).norm(), 1e-9);
    EXPECT_LT((c.normal - Eigen::Vector3d(1, 0, 0)).norm(), 1e-9);
    EXPECT_NEAR(c.normal_error_deg, 0.0, 1e-6);
  }
}

// A sphere of radius R = 50 mm; the planned contact at (52, 0, 0) mm with a normal tilted 20 deg in
// the xy plane. The pad's centre p + s n touches when |p + s n| = R + r:
// s = -p.n + sqrt((p.n)^2 - |p|^2 + (R + r)^2) = 6.3419 mm, a travel of r - s = 1.6581 mm
// (the nearest point is 2 mm away); the contact lies on the ray to the centre, R (p + s n) / |p + s n|.
TEST(GroundTruthPadTest, OnASphereTouchesWhereTheHandComputedCastDoes) {
  const double R = 0.05, r = 0.008, phi = 20.0 * M_PI / 180.0;
  const Eigen::Vector3d contact(0.052, 0, 0), n(std::cos(phi), std::sin(phi), 0);
  const GroundTruthContact c = CastPadOnTruth(contact, n, r, Sphere(R), Pad(r));
  ASSERT_EQ(c.cast, PadCast::kTouches);
  const double pn = contact.dot(n), s = -pn + std::sqrt(pn * pn - contact.squaredNorm() + (R + r) * (R + r));
  EXPECT_NEAR(s, 0.0063419, 1e-7);
  EXPECT_NEAR(c.signed_gap, r - s, 1e-6);
  const Eigen::Vector3d center = contact + s * n;
  EXPECT_LT((c.point - R * center.normalized()).norm(), 1e-6);
  EXPECT_LT((c.normal - center.normalized()).norm(), 1e-6);
  EXPECT_LT(c.cast_steps, 100);
}

// A pad whose line passes beside the object, or that would touch only beyond max_travel, misses:
// on air, no gap; the score then uses the nearest point (the grasp had the finger reached).
TEST(GroundTruthPadTest, AMissIsOnAir) {
  const double R = 0.05, r = 0.008;
  const GroundTruthContact beside = CastPadOnTruth(Eigen::Vector3d(0, 0.07, 0), Eigen::Vector3d(1, 0, 0), r, Sphere(R), Pad(r));
  EXPECT_EQ(beside.cast, PadCast::kMisses);
  EXPECT_TRUE(beside.on_air);
  EXPECT_FALSE(std::isfinite(beside.signed_gap));
  // 70 mm out: beyond the default 50 mm of travel, within 100 mm.
  const Eigen::Vector3d far(0.12, 0, 0);
  EXPECT_EQ(CastPadOnTruth(far, Eigen::Vector3d(1, 0, 0), r, Sphere(R), Pad(r)).cast, PadCast::kMisses);
  GroundTruthOptions longer = Pad(r);
  longer.max_travel = 0.1;
  const GroundTruthContact reached = CastPadOnTruth(far, Eigen::Vector3d(1, 0, 0), r, Sphere(R), longer);
  ASSERT_EQ(reached.cast, PadCast::kTouches);
  EXPECT_NEAR(reached.signed_gap, 0.07, 1e-6);
  EXPECT_TRUE(reached.on_air);

  Grasp g = EquatorGrasp(0.05);
  g.contacts[0].position = Eigen::Vector3d(0.0, 0.0, 0.07);  // planned above the sphere, approaching along -x
  WrenchQualityOptions wrench;
  wrench.torque_scale = 0.05;
  const GroundTruthScore score = ScoreGraspOnGroundTruth(g, Sphere(R), Eigen::Vector3d::Zero(), wrench, Pad(r));
  EXPECT_EQ(score.contacts[0].cast, PadCast::kMisses);
  EXPECT_LT((score.contacts[0].point - Eigen::Vector3d(0, 0, R)).norm(), 1e-12);
  EXPECT_EQ(score.contacts_on_air, 1);
  EXPECT_FALSE(std::isfinite(score.max_gap));
  EXPECT_FALSE(score.Holds());
}

// The object stands out of the planned surface: a start that overlaps it (or lies inside it)
// backs off along the normal, and the pad touches before the planned contact (negative gap).
TEST(GroundTruthPadTest, AStartInsideBacksOff) {
  const double R = 0.05, r = 0.008;
  // Planned 20 mm inside: the start, 18 mm out along x, is still 2 mm inside the sphere.
  const GroundTruthContact inside = CastPadOnTruth(Eigen::Vector3d(0.03, 0, 0), Eigen::Vector3d(1, 0, 0), r, Sphere(R), Pad(r));
  ASSERT_EQ(inside.cast, PadCast::kTouches);
  EXPECT_NEAR(inside.signed_gap, -0.02, 1e-6);
  EXPECT_NEAR(inside.gap, 0.02, 1e-6);
  EXPECT_LT((inside.point - Eigen::Vector3d(R, 0, 0)).norm(), 1e-9);
  EXPECT_FALSE(inside.on_air);
  // Planned 14 mm inside: the start is outside but the pad overlaps the sphere.
  const GroundTruthContact overlaps = CastPadOnTruth(Eigen::Vector3d(0.036, 0, 0), Eigen::Vector3d(1, 0, 0), r, Sphere(R), Pad(r));
  ASSERT_EQ(overlaps.cast, PadCast::kTouches);
  EXPECT_NEAR(overlaps.signed_gap, -0.014, 1e-6);
  // Too little room to back off: reported as starting inside, not as a touch.
  GroundTruthOptions tight = Pad(r);
  tight.max_back_off = 0.005;
  EXPECT_EQ(CastPadOnTruth(Eigen::Vector3d(0.03, 0, 0), Eigen::Vector3d(1, 0, 0), r, Sphere(R), tight).cast,
            PadCast::kStartsInside);
}

TEST(GroundTruthPadTest, OptionsAreChecked) {
  GroundTruthOptions o;
  EXPECT_TRUE(o.Check());
  EXPECT_EQ(o.PadRadius(2), 0.0);
  o.pad_radius = {0.008, 0.006};
  EXPECT_EQ(o.PadRadius(1), 0.006);
  EXPECT_EQ(o.PadRadius(2), 0.006);  // the last one for the rest
  o.pad_radius = {-0.001};
  std::string why;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("pad radius"), std::string::npos);
  o = {};
  o.max_travel = 0.0;
  EXPECT_FALSE(o.Check());
}

}  // namespace
}  // namespace fvg
