#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "fvg/core/error.h"
#include "fvg/hand/hand.h"
#include "fvg/hand/kinematics.h"
#include "fvg_test.h"

namespace fvg {
namespace {

constexpr double kDeg = M_PI / 180.0;

Rigid3d Palm() { return PalmPoseAt(Eigen::Vector3d(0.1, -0.2, 0.06), 0.3, 0.12); }

TEST(HandModelTest, ShippedTriFingerFileMatchesTheBuiltInHand) {
  const HandModel file = ReadHandModel(testing::SourceDatasets() / "hands" / "trifinger.json");
  const HandModel code = MakeTriFingerHand();
  ASSERT_EQ(file.finger_count(), 3);
  EXPECT_EQ(file.total_dof(), 9);
  for (int f = 0; f < 3; ++f) {
    const Eigen::Vector3d q(0.2, -0.4, 1.1);
    EXPECT_LT((FingertipPosition(file.fingers[f], Palm(), q) - FingertipPosition(code.fingers[f], Palm(), q)).norm(), 1e-12);
  }
  // Fingers 120 degrees apart around the palm.
  const Eigen::Vector3d b0 = file.fingers[0].palm_from_base.translation, b1 = file.fingers[1].palm_from_base.translation;
  EXPECT_NEAR(std::acos(b0.normalized().dot(b1.normalized())) / kDeg, 120.0, 1e-9);
}

TEST(HandModelTest, FourFingerFileAndExplicitBasePoses) {
  const HandModel four = ReadHandModel(testing::SourceDatasets() / "hands" / "four-finger.json");
  ASSERT_EQ(four.finger_count(), 4);
  for (int f = 0; f < 4; ++f) {
    const Eigen::Vector3d b = four.fingers[f].palm_from_base.translation;
    EXPECT_NEAR(std::atan2(b.y(), b.x()), std::remainder(f * 90.0 * kDeg, 2 * M_PI), 1e-12);
  }
  // "base" as an explicit pose: 90 deg about z, at (0, 0.04, 0) -- the same frame as azimuth 90.
  Json json = HandModelToJson(four);
  json["fingers"][1]["base"] = {{"rotation_wxyz", {std::cos(M_PI / 4), 0, 0, std::sin(M_PI / 4)}},
                                {"translation", {0.0, 0.04, 0.0}}};
  const HandModel explicit_pose = ParseHandModel(json, "explicit");
  const Eigen::Vector3d q(0.2, -0.3, 0.8);
  EXPECT_LT((FingertipPosition(explicit_pose.fingers[1], Palm(), q) - FingertipPosition(four.fingers[1], Palm(), q)).norm(), 1e-9);
}

TEST(HandModelTest, RoundTripsThroughJsonAndRejectsBadFiles) {
  const HandModel hand = MakeSymmetricHand(4);
  const HandModel back = ParseHandModel(HandModelToJson(hand));
  ASSERT_EQ(back.finger_count(), 4);
  const Eigen::Vector3d q(0.1, -0.5, 0.9);
  EXPECT_LT((FingertipPosition(back.fingers[3], Palm(), q) - FingertipPosition(hand.fingers[3], Palm(), q)).norm(), 1e-12);

  Json bad = HandModelToJson(hand);
  bad["fingers"][1]["joints"][2]["lower_deg"] = 200.0;  // above upper
  EXPECT_THROW(ParseHandModel(bad, "bad.json"), Error);
  // A name that is not a string names the key (JSON's own type error would name nothing).
  Json named = HandModelToJson(hand);
  named["fingers"][0]["name"] = Json{{"azimuth_deg", 0}};
  try {
    ParseHandModel(named, "named.json");
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("named.json: fingers[0]: \"name\" must be a string"), std::string::npos)
        << e.what();
  }
  testing::TempDir dir;
  const auto path = dir.path() / "broken.json";
  std::ofstream(path) << "{ \"fingers\": [ { \"joints\": [] } ] }";
  try {
    ReadHandModel(path);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("broken.json"), std::string::npos) << e.what();
  }
}

TEST(KinematicsTest, ForwardKinematicsOfAStraightFingerIsHandComputed) {
  const HandModel hand = MakeTriFingerHand();
  // At q = 0 finger 0 hangs straight down from its base at (0.04, 0, 0) in the palm frame:
  // tip = base - (0.02 + 0.13 + 0.13) z.
  const Rigid3d identity;
  const Eigen::Vector3d tip = FingertipPosition(hand.fingers[0], identity, Eigen::Vector3d::Zero());
  EXPECT_LT((tip - Eigen::Vector3d(0.04, 0, -0.28)).norm(), 1e-12);
  // Distal at +90 deg: the last link points along -x (inward): tip = (0.04 - 0.13, 0, -0.15).
  const Eigen::Vector3d bent = FingertipPosition(hand.fingers[0], identity, Eigen::Vector3d(0, 0, 90 * kDeg));
  EXPECT_LT((bent - Eigen::Vector3d(0.04 - 0.13, 0, -0.15)).norm(), 1e-12);
}

TEST(KinematicsTest, JacobianMatchesFiniteDifferences) {
  const HandModel hand = MakeTriFingerHand();
  const Eigen::Vector3d q(0.3, -0.6, 1.2);
  for (const auto& finger : hand.fingers) {
    const Eigen::MatrixXd j = FingertipJacobian(finger, Palm(), q);
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d dq = Eigen::Vector3d::Zero();
      dq[k] = 1e-6;
      const Eigen::Vector3d fd =
          (FingertipPosition(finger, Palm(), q + dq) - FingertipPosition(finger, Palm(), q - dq)) / 2e-6;
      EXPECT_LT((fd - j.col(k)).norm(), 1e-8);
    }
  }
}

TEST(KinematicsTest, ConditionNumbers) {
  EXPECT_NEAR(ConditionNumber(Eigen::Vector3d(1, 2, 4).asDiagonal().toDenseMatrix()), 4.0, 1e-12);
  Eigen::MatrixXd singular = Eigen::MatrixXd::Identity(3, 3);
  singular(2, 2) = 0;
  EXPECT_TRUE(std::isinf(ConditionNumber(singular)));
  // Block diagonal: largest sigma over fingers 5, smallest 0.5.
  EXPECT_NEAR(HandConditionNumber({Eigen::Vector3d(1, 2, 5).asDiagonal().toDenseMatrix(),
                                   Eigen::Vector3d(0.5, 1, 1).asDiagonal().toDenseMatrix()}),
              10.0, 1e-12);
  // A fully stretched finger is singular (all joint axes' lever arms are parallel to the link).
  const HandModel hand = MakeTriFingerHand();
  EXPECT_GT(ConditionNumber(FingertipJacobian(hand.fingers[0], Palm(), Eigen::Vector3d(0, 0, 0))), 1e6);
}

TEST(KinematicsTest, ClikReachesReachableTargetsWithinTolerance) {
  const HandModel hand = MakeTriFingerHand();
  ClikOptions options;
  options.tolerance = 1e-5;
  const std::vector<Eigen::Vector3d> truths = {{0.2, -0.5, 1.0}, {-0.4, -0.9, 1.6}, {0.5, 0.1, 0.6}};
  for (const auto& finger : hand.fingers) {
    for (const auto& q_true : truths) {
      const Eigen::Vector3d target = FingertipPosition(finger, Palm(), q_true);
      const IkResult r = SolveFingerIk(finger, Palm(), target, finger.rest, options);
      EXPECT_TRUE(r.ok()) << ToString(r.status) << " error " << r.error;
      EXPECT_LT((FingertipPosition(finger, Palm(), r.joints) - target).norm(), options.tolerance);
      EXPECT_TRUE(finger.WithinLimits(r.joints));
    }
  }
}

TEST(KinematicsTest, ClikRefusesUnreachableTargets) {
  const HandModel hand = MakeTriFingerHand();
  const FingerModel& finger = hand.fingers[1];
  const Eigen::Vector3d first_joint = Palm() * finger.palm_from_base.translation;
  // 0.30 m from the first joint: beyond the reach 0.02 + 0.13 + 0.13 = 0.28 m.
  const Eigen::Vector3d far = first_joint + 0.30 * Eigen::Vector3d(0.3, 0.2, -1).normalized();
  const IkResult r = SolveFingerIk(finger, Palm(), far, finger.rest);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.status, IkStatus::kNotConverged);
  // Above the palm (fingers hang down): only reachable beyond the proximal joint limits.
  const Eigen::Vector3d above = Palm() * Eigen::Vector3d(0.04, 0.0, 0.1);
  EXPECT_FALSE(SolveFingerIk(hand.fingers[0], Palm(), above, hand.fingers[0].rest).ok());
}

TEST(KinematicsTest, PalmSearchFindsAReachableWellConditionedHeight) {
  const HandModel hand = MakeTriFingerHand();
  const Eigen::Vector3d c(0, 0, 0.05);
  std::vector<Eigen::Vector3d> contacts;
  for (int i = 0; i < 3; ++i) contacts.push_back(c + 0.08 * Eigen::Vector3d(std::cos(i * 120 * kDeg), std::sin(i * 120 * kDeg), 0));
  const PalmSearchResult r = ChoosePalmPose(hand, c, 0.0, contacts);
  ASSERT_TRUE(r.found) << r.message;
  EXPECT_GT(r.height, 0.0);
  for (int f = 0; f < 3; ++f) {
    EXPECT_LT((FingertipPosition(hand.fingers[f], r.world_from_palm, r.finger_solutions[f].joints) - contacts[f]).norm(), 1e-4);
  }
  // The chosen height is at least as well conditioned as every other feasible sampled height.
  for (double h = 0.0; h <= 0.5; h += 0.05) {
    const Rigid3d palm = PalmPoseAt(c, 0.0, h);
    double worst = 0;
    bool feasible = true;
    for (int f = 0; f < 3 && feasible; ++f) {
      const IkResult ik = SolveFingerIk(hand.fingers[f], palm, contacts[f], hand.fingers[f].rest);
      feasible = ik.ok();
      worst = std::max(worst, ik.condition);
    }
    if (feasible) {
      EXPECT_LE(r.worst_condition, worst + 1e-9) << "height " << h;
    }
  }
  // A sphere far larger than the hand: no height works.
  std::vector<Eigen::Vector3d> huge;
  for (int i = 0; i < 3; ++i) huge.push_back(c + 0.6 * Eigen::Vector3d(std::cos(i * 120 * kDeg), std::sin(i * 120 * kDeg), 0));
  EXPECT_FALSE(ChoosePalmPose(hand, c, 0.0, huge).found);
}

}  // namespace
}  // namespace fvg
