#include <gtest/gtest.h>

#include "fvg/core/rigid3.h"

namespace fvg {
namespace {

TEST(Rigid3d, ComposesAndInverts) {
  const Rigid3d b_from_a(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ())), {1, 2, 3});
  const Rigid3d c_from_b(Eigen::Quaterniond(Eigen::AngleAxisd(-1.1, Eigen::Vector3d::UnitX())), {0, -1, 0.5});
  const Eigen::Vector3d x(0.2, -0.4, 0.9);
  EXPECT_LT(((c_from_b * b_from_a) * x - c_from_b * (b_from_a * x)).norm(), 1e-12);
  EXPECT_LT((b_from_a.Inverse() * (b_from_a * x) - x).norm(), 1e-12);
  // Rotation by 90° about z of (1,0,0) plus translation, by hand.
  const Rigid3d quarter(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ())), {0, 0, 1});
  EXPECT_LT((quarter * Eigen::Vector3d(1, 0, 0) - Eigen::Vector3d(0, 1, 1)).norm(), 1e-12);
}

TEST(Rigid3d, ValidityChecks) {
  std::string why;
  Rigid3d p;
  EXPECT_TRUE(p.IsValid(&why));
  p.rotation = Eigen::Quaterniond(1, 1, 0, 0);  // norm sqrt(2)
  EXPECT_FALSE(p.IsValid(&why));
  EXPECT_NE(why.find("unit"), std::string::npos);
  p = Rigid3d();
  p.translation.x() = std::nan("");
  EXPECT_FALSE(p.IsValid(&why));
  EXPECT_TRUE(IsRotationMatrix(Eigen::Matrix3d::Identity()));
  EXPECT_FALSE(IsRotationMatrix(-Eigen::Matrix3d::Identity(), 1e-6, &why));  // reflection
  EXPECT_FALSE(IsRotationMatrix(2 * Eigen::Matrix3d::Identity(), 1e-6, &why));
}

}  // namespace
}  // namespace fvg
