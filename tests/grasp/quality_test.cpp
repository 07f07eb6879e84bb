#include <gtest/gtest.h>

#include <Eigen/LU>
#include <array>
#include <iostream>
#include <cmath>
#include <numbers>
#include <limits>
#include <random>

#include "fvg/core/error.h"
#include "fvg/grasp/quality.h"

namespace fvg {
namespace {

Eigen::Vector3d Polar(double degrees, double radius = 1.0) {
  return radius * Eigen::Vector3d(std::cos(degrees * (std::numbers::pi / 180.0)), std::sin(degrees * (std::numbers::pi / 180.0)), 0.0);
}

TEST(GraspGeometryTest, EquilateralGraspOnACircle) {
  // Contacts at 90, 210, 330 deg on a circle of radius 2 with radial normals: CEI = EEGI = 0,
  // the outer triangle is the circumscribed equilateral triangle: area 3 sqrt(3) r^2.
  std::vector<Eigen::Vector3d> p, n;
  for (double a : {90.0, 210.0, 330.0}) { p.push_back(Polar(a, 2.0)); n.push_back(Polar(a)); }
  const GraspGeometry g = EvaluateGraspGeometry(p, n);
  ASSERT_FALSE(g.degenerate);
  EXPECT_NEAR(g.cei_deg, 0.0, 1e-9);
  EXPECT_NEAR(g.eegi_deg, 0.0, 1e-9);
  ASSERT_TRUE(g.prism_bounded);
  EXPECT_NEAR(g.prism_area, 3.0 * std::sqrt(3.0) * 4.0, 1e-9);
  EXPECT_NEAR(std::abs(g.plane_normal.z()), 1.0, 1e-12);
}

TEST(GraspGeometryTest, TiltedNormalsGiveTheMeanTilt) {
  // Normals tilted out of the grip plane by 10, 20 and 30 deg: alpha_j = 90 - tilt, CEI = 20 deg;
  // their projections are still radial: EEGI = 0 and the same outer triangle.
  std::vector<Eigen::Vector3d> p, n;
  const double angles[3] = {90.0, 210.0, 330.0}, tilts[3] = {10.0, 20.0, 30.0};
  for (int i = 0; i < 3; ++i) {
    p.push_back(Polar(angles[i]));
    n.push_back(std::cos(tilts[i] * (std::numbers::pi / 180.0)) * Polar(angles[i]) + std::sin(tilts[i] * (std::numbers::pi / 180.0)) * Eigen::Vector3d::UnitZ());
  }
  const GraspGeometry g = EvaluateGraspGeometry(p, n);
  EXPECT_NEAR(g.cei_deg, 20.0, 1e-9);
  EXPECT_NEAR(g.eegi_deg, 0.0, 1e-9);
  EXPECT_NEAR(g.prism_area, 3.0 * std::sqrt(3.0), 1e-9);
}

TEST(GraspGeometryTest, RightTriangleWorkedByHand) {
  // p1 = (1,0) n1 = (1,0); p2 = (0,1) n2 = (0,1); p3 = (-1,-1) n3 = (-1,-1)/sqrt2.
  // Projected normal angles 0, 90, 225: pair angles 90, 135, 135 -> EEGI = (30 + 15 + 15) / 3 = 20.
  // Lines x = 1, y = 1, x + y = -2: vertices (1,1), (1,-3), (-3,1): legs 4 and 4, area 8.
  const std::vector<Eigen::Vector3d> p = {{1, 0, 0.5}, {0, 1, 0.5}, {-1, -1, 0.5}};
  const std::vector<Eigen::Vector3d> n = {{1, 0, 0}, {0, 1, 0}, Eigen::Vector3d(-1, -1, 0).normalized()};
  const GraspGeometry g = EvaluateGraspGeometry(p, n);
  EXPECT_NEAR(g.cei_deg, 0.0, 1e-9);
  EXPECT_NEAR(g.eegi_deg, 20.0, 1e-9);
  ASSERT_TRUE(g.prism_bounded);
  EXPECT_NEAR(g.prism_area, 8.0, 1e-9);
  ASSERT_EQ(g.prism_vertices.size(), 3u);
  for (const auto& v : g.prism_vertices) EXPECT_NEAR(v.z(), 0.5, 1e-12);
}

TEST(GraspGeometryTest, CollinearContactsAreDegenerate) {
  const std::vector<Eigen::Vector3d> p = {{0, 0, 0}, {1, 0, 0}, {2.5, 0, 0}};
  const std::vector<Eigen::Vector3d> n = {{0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
  const GraspGeometry g = EvaluateGraspGeometry(p, n);
  EXPECT_TRUE(g.degenerate);
  EXPECT_FALSE(g.prism_bounded);
  EXPECT_EQ(g.prism_area, 0.0);
}

TEST(GraspGeometryTest, ParallelLinesGiveAnUnboundedPrism) {
  // Lines x = 1, x = -1, y = 1: a half-strip. Pair angles 180, 90, 90: EEGI = (60 + 30 + 30) / 3 = 40.
  const std::vector<Eigen::Vector3d> p = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}};
  const std::vector<Eigen::Vector3d> n = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}};
  const GraspGeometry g = EvaluateGraspGeometry(p, n);
  EXPECT_FALSE(g.degenerate);
  EXPECT_NEAR(g.eegi_deg, 40.0, 1e-9);
  EXPECT_FALSE(g.prism_bounded);
}

// The planner's two-stage evaluator gives the same numbers as EvaluateGraspGeometry.
TEST(GraspGeometryTest, TwoStageEvaluatorMatchesTheOneCall) {
  std::mt19937 random(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  GraspGeometryEvaluator evaluator;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 3 + trial % 3;
    std::vector<Eigen::Vector3d> p(n), nn(n);
    for (int i = 0; i < n; ++i) {
      p[i] = Eigen::Vector3d(u(random), u(random), 0.2 * u(random));
      nn[i] = (p[i] + 0.3 * Eigen::Vector3d(u(random), u(random), u(random))).normalized();
    }
    const GraspGeometry one = EvaluateGraspGeometry(p, nn);
    GraspGeometry two;
    evaluator.Indices(p.data(), nn.data(), n, &two);
    evaluator.Prism(&two, true);
    EXPECT_EQ(one.degenerate, two.degenerate);
    EXPECT_EQ(one.cei_deg, two.cei_deg);
    EXPECT_EQ(one.eegi_deg, two.eegi_deg);
    EXPECT_EQ(one.prism_bounded, two.prism_bounded);
    EXPECT_EQ(one.prism_area, two.prism_area);
    EXPECT_EQ(one.prism_vertices.size(), two.prism_vertices.size());
  }
}

TEST(GraspGeometryTest, FourContactsOnASquare) {
  // Four fingers at 0, 90, 180, 270 deg, radius 1: gaps of 90 = 360/4 -> EEGI 0; outer square side 2.
  std::vector<Eigen::Vector3d> p, n;
  for (double a : {0.0, 90.0, 180.0, 270.0}) { p.push_back(Polar(a)); n.push_back(Polar(a)); }
  const GraspGeometry g = EvaluateGraspGeometry(p, n);
  EXPECT_NEAR(g.cei_deg, 0.0, 1e-9);
  EXPECT_NEAR(g.eegi_deg, 0.0, 1e-9);
  EXPECT_NEAR(g.prism_area, 4.0, 1e-9);
}

// Exact epsilon by brute force: every 6-subset of the primitive wrenches spans a hyperplane;
// the supporting ones (all wrenches on one side) are the hull's facet planes, and epsilon is the
// smallest distance from the origin to them. Independent of qhull; fine for 12 wrenches (924 subsets).
double BruteForceEpsilon(const Eigen::MatrixXd& w) {
  const int count = static_cast<int>(w.cols());
  double best = std::numeric_limits<double>::infinity();
  std::vector<int> idx = {0, 1, 2, 3, 4, 5};
  for (;;) {
    // Hyperplane normal . x = offset through the 6 points: normal = null vector of [x_i - x_0].
    Eigen::Matrix<double, 5, 6> diffs;
    for (int r = 0; r < 5; ++r) diffs.row(r) = (w.col(idx[r + 1]) - w.col(idx[0])).transpose();
    Eigen::FullPivLU<Eigen::Matrix<double, 5, 6>> lu(diffs);
    if (lu.rank() == 5) {
      const Eigen::VectorXd normal = lu.kernel().col(0).normalized();
      const double offset = normal.dot(w.col(idx[0]));
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (int c = 0; c < count; ++c) {
        const double v = normal.dot(w.col(c)) - offset;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
      if (hi <= 1e-9 || lo >= -1e-9) best = std::min(best, std::abs(offset));
    }
    int k = 5;
    while (k >= 0 && idx[k] == count - 6 + k) --k;
    if (k < 0) break;
    ++idx[k];
    for (int j = k + 1; j < 6; ++j) idx[j] = idx[j - 1] + 1;
  }
  return best;
}

// Three contacts 120 deg apart on the equator of a sphere of radius r, cones of m = 4 edges along
// +-z and +-e_phi (t1 = z), torque about the centre divided by r (the sphere's radius: the
// object scale the planner uses, WrenchQualityOptions::torque_scale). With d = (a, b) a unit direction of wrench space the
// hull's support is h(d) = max_j [-a.e_j + mu max(|a_z - b.e_phi_j|, |a.e_phi_j + b_z|)] and
// epsilon = min_d h(d) (docs/planner.md). Worked by hand along three families of directions:
//   pure torque about z (b = z):                  h = mu
//   pure force toward a contact (a = e_0):         h = 1/2 + (sqrt(3)/2) mu
//   a_h = 0, b_z = 0, b_h || e_phi_0, a_z = |b_h|/4: h = 3 mu / sqrt(17)
// so epsilon <= min of these. The exact value (minimum over all directions) has no short closed
// form for m = 4; it is checked against the brute-force facet enumeration above, and it does not
// depend on r (the torque scale makes epsilon size-free) nor on the grasp's azimuth.
TEST(WrenchQualityTest, EquilateralSphereGraspAgainstIndependentTruth) {
  for (double mu : {0.3, 0.5, 1.0}) {
    double first = -1.0;
    for (double radius : {0.05, 0.2}) {
      for (double azimuth : {0.0, 17.0}) {
        const Eigen::Vector3d c(0.1, 0.2, 0.3);
        std::vector<Eigen::Vector3d> p, n;
        for (double a : {0.0, 120.0, 240.0}) {
          p.push_back(c + Polar(a + azimuth, radius));
          n.push_back(Polar(a + azimuth));
        }
        WrenchQualityOptions options;
        options.friction = mu;
        options.cone_edges = 4;
        options.torque_scale = radius;
        const WrenchQuality q = EvaluateWrenchQuality(p, n, c, options);
        ASSERT_TRUE(q.force_closure) << q.message;
        const double bound = std::min({mu, 0.5 + std::sqrt(3.0) / 2.0 * mu, 3.0 * mu / std::sqrt(17.0)});
        EXPECT_LE(q.epsilon_l1, bound + 1e-12);
        EXPECT_NEAR(q.epsilon_l1, BruteForceEpsilon(PrimitiveWrenches(p, n, c, options)), 1e-9);
        if (first < 0) first = q.epsilon_l1;
        EXPECT_NEAR(q.epsilon_l1, first, 1e-9) << "r " << radius << " azimuth " << azimuth;
      }
    }
  }
}

TEST(WrenchQualityTest, FrictionlessOrOneSidedGraspsAreNotForceClosure) {
  const Eigen::Vector3d c = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> p, n;
  for (double a : {0.0, 120.0, 240.0}) { p.push_back(Polar(a)); n.push_back(Polar(a)); }
  WrenchQualityOptions frictionless;
  frictionless.friction = 0.0;
  frictionless.torque_scale = 1.0;
  EXPECT_FALSE(EvaluateWrenchQuality(p, n, c, frictionless).force_closure);
  // All three contacts on one side (within 60 deg): the object can escape.
  std::vector<Eigen::Vector3d> p2, n2;
  for (double a : {0.0, 30.0, 60.0}) { p2.push_back(Polar(a)); n2.push_back(Polar(a)); }
  WrenchQualityOptions options;
  options.torque_scale = 1.0;
  EXPECT_FALSE(EvaluateWrenchQuality(p2, n2, c, options).force_closure);
  EXPECT_EQ(EvaluateWrenchQuality(p2, n2, c, options).epsilon_l1, 0.0);
}

// The normal error margin. Three contacts 120 deg apart on the equator of a sphere, every normal
// tilted up by beta (n = cos(beta) e_r + sin(beta) z, as on a cone standing on its tip): a pushing
// force in the cone of half-angle alpha = atan(mu) around -n has a z component of at most
// -sin(beta) + mu cos(beta) (the cone's first edge is in the vertical plane), so no force
// pushes up when beta >= alpha and the grasp cannot be force closure; below, it is (as at
// beta = 0). Narrowed by a margin m the cones' half-angle is alpha - m: robust force closure
// exactly when beta < alpha - m.
TEST(WrenchQualityTest, NormalMarginNarrowsTheFrictionCones) {
  const double mu = 0.5, alpha_deg = std::atan(mu) * 180.0 / M_PI;  // 26.57 deg
  const Eigen::Vector3d c(0.0, 0.0, 0.1);
  for (const double beta_deg : {5.0, 10.0, 20.0, 30.0}) {
    const double beta = beta_deg * M_PI / 180.0;
    std::vector<Eigen::Vector3d> p, n;
    for (double a : {0.0, 120.0, 240.0}) {
      p.push_back(c + Polar(a, 0.05));
      n.push_back(std::cos(beta) * Polar(a) + std::sin(beta) * Eigen::Vector3d::UnitZ());
    }
    for (const double margin_deg : {0.0, 10.0, 20.0}) {
      WrenchQualityOptions options;
      options.friction = mu;
      options.torque_scale = 0.05;
      options.normal_margin_deg = margin_deg;
      const WrenchQuality q = EvaluateWrenchQuality(p, n, c, options);
      EXPECT_EQ(q.force_closure, beta_deg < alpha_deg) << "beta " << beta_deg;
      EXPECT_EQ(q.robust_force_closure, beta_deg < alpha_deg - margin_deg) << "beta " << beta_deg << " margin " << margin_deg;
      // Both hulls at once: the same result.
      const WrenchQuality both = EvaluateWrenchQuality(p, n, c, options, /*concurrent_hulls=*/true);
      EXPECT_EQ(both.force_closure, q.force_closure);
      EXPECT_EQ(both.robust_force_closure, q.robust_force_closure) << "beta " << beta_deg << " margin " << margin_deg;
      EXPECT_EQ(both.epsilon_l1, q.epsilon_l1);
      EXPECT_EQ(both.hull_facets, q.hull_facets);
      EXPECT_EQ(both.message, q.message);
      // From one hull: the same answer.
      EXPECT_EQ(RobustForceClosure(p, n, c, options), beta_deg < alpha_deg - margin_deg)
          << "beta " << beta_deg << " margin " << margin_deg;
      EXPECT_EQ(q.normal_margin_deg, margin_deg);
      // The margin changes only the robust test: epsilon is that of the given cones.
      WrenchQualityOptions plain = options;
      plain.normal_margin_deg = 0.0;
      EXPECT_EQ(q.epsilon_l1, EvaluateWrenchQuality(p, n, c, plain).epsilon_l1);
    }
  }
  WrenchQualityOptions bad;
  bad.normal_margin_deg = 90.0;
  EXPECT_FALSE(bad.Check());
}

// Robust force closure from the narrowed cones' hull alone is the two-hull test's answer: on
// 400 random three- and four-contact grasps on a sphere (normals tilted by up to 40 deg, so that
// both answers occur), with margins of 0, 5, 10 and 45 deg (45 closes the cones at mu 0.5).
TEST(WrenchQualityTest, RobustForceClosureFromOneHullIsTheTwoHullTest) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  auto random_unit = [&] {
    Eigen::Vector3d v;
    do v = Eigen::Vector3d(unit(rng), unit(rng), unit(rng)); while (!(v.norm() > 0.1 && v.norm() <= 1.0));
    return v.normalized();
  };
  const Eigen::Vector3d c(0.0, 0.0, 0.1);
  int closed = 0, open = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int contacts = 3 + trial % 2;
    std::vector<Eigen::Vector3d> p, n;
    for (int k = 0; k < contacts; ++k) {
      const Eigen::Vector3d r = random_unit();
      p.push_back(c + 0.05 * r);
      const Eigen::Vector3d tilt = (random_unit() - random_unit().dot(r) * r);
      const double angle = 40.0 * M_PI / 180.0 * (0.5 + 0.5 * unit(rng));
      n.push_back(tilt.norm() > 1e-6 ? (std::cos(angle) * r + std::sin(angle) * tilt.normalized()).normalized() : r);
    }
    WrenchQualityOptions options;
    options.friction = 0.5;
    options.torque_scale = 0.05;
    options.normal_margin_deg = std::array<double, 4>{0.0, 5.0, 10.0, 45.0}[trial % 4];
    const bool two_hulls = EvaluateWrenchQuality(p, n, c, options).robust_force_closure;
    EXPECT_EQ(RobustForceClosure(p, n, c, options), two_hulls) << "trial " << trial;
    closed += two_hulls;
    open += !two_hulls;
  }
  std::cout << closed << " of 400 robust force closure\n";
  EXPECT_GE(closed, 40);
  EXPECT_GE(open, 40);
}

// epsilon is defined only with a torque scale: without one it is an error, not a per-grasp guess.
TEST(WrenchQualityTest, NeedsATorqueScale) {
  std::vector<Eigen::Vector3d> p, n;
  for (double a : {0.0, 120.0, 240.0}) { p.push_back(Polar(a)); n.push_back(Polar(a)); }
  EXPECT_THROW(EvaluateWrenchQuality(p, n, Eigen::Vector3d::Zero(), WrenchQualityOptions{}), Error);
  // Doubling lambda halves every torque: epsilon changes, as it must for one fixed grasp.
  WrenchQualityOptions one, two;
  one.torque_scale = 1.0;
  two.torque_scale = 2.0;
  EXPECT_NE(EvaluateWrenchQuality(p, n, Eigen::Vector3d::Zero(), one).epsilon_l1,
            EvaluateWrenchQuality(p, n, Eigen::Vector3d::Zero(), two).epsilon_l1);
}

}  // namespace
}  // namespace fvg
