// Pose refinement on synthetic tracks with known truth (tests/calib/synthetic_scene.h).
#include <gtest/gtest.h>

#include <cmath>

#include "fvg/calib/bundle_adjustment.h"
#include "fvg/calib/pose_errors.h"
#include "fvg/calib/pose_refinement.h"
#include "fvg/core/error.h"
#include "fvg_test.h"
#include "synthetic_scene.h"

namespace fvg {
namespace {

using testing::MakeSyntheticScene;
using testing::PerturbCameras;
using testing::PosesOf;
using testing::StationCameras;

PoseRefinementOptions QuietOptions() {
  PoseRefinementOptions options;
  options.progress = false;
  return options;
}

TEST(ComparePoses, SharedRigidMotionIsRelativeZeroAndRecoveredAsOffset) {
  const auto truth = StationCameras(DefaultIntrinsics(), 4, 8);
  // Move the whole world by a known motion: tilt 2 deg about x, yaw 5 deg, shift (3, -4, 2) mm.
  const Eigen::Matrix3d tilt = Eigen::AngleAxisd(2 * testing::kTestPi / 180, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Matrix3d yaw = Eigen::AngleAxisd(5 * testing::kTestPi / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Rigid3d moved_from_true(Eigen::Matrix3d(tilt * yaw), Eigen::Vector3d(0.003, -0.004, 0.002));
  std::vector<Rigid3d> estimated;
  for (const Camera& c : truth) estimated.push_back(c.cam_from_world * moved_from_true.Inverse());
  const PoseComparison cmp = ComparePoses(estimated, PosesOf(truth));
  EXPECT_NEAR(cmp.relative_rigid.rotation_max_deg, 0.0, 1e-6);
  EXPECT_NEAR(cmp.relative_rigid.center_max_m, 0.0, 1e-9);
  EXPECT_GT(cmp.absolute.rotation_mean_deg, 4.0);  // ~ the 5.4 deg combined rotation
  // The offset maps estimated -> true: the inverse of moved_from_true.
  EXPECT_NEAR(cmp.rigid_offset.tilt_deg(), 2.0, 1e-6);
  EXPECT_NEAR(std::abs(cmp.rigid_offset.yaw_deg()), 5.0, 0.01);
  EXPECT_NEAR(cmp.similarity_offset.scale, 1.0, 1e-9);
  const Eigen::Vector3d shift = moved_from_true.Inverse().translation;
  EXPECT_NEAR(cmp.rigid_offset.height_m(), shift.z(), 1e-9);
  // Undoing it gives the truth back.
  const auto undone = ApplySharedOffset(estimated, cmp.rigid_offset);
  EXPECT_NEAR(ComparePoses(undone, PosesOf(truth)).absolute.center_max_m, 0.0, 1e-9);
}

struct ErrorLevel {
  double rotation_deg, center_m, hand_eye_deg, hand_eye_m;
};

class RecoverInjectedErrors : public ::testing::TestWithParam<ErrorLevel> {};

TEST_P(RecoverInjectedErrors, RelativeErrorDropsFiveFoldAndTableFixesTiltAndHeight) {
  const ErrorLevel level = GetParam();
  const auto truth = StationCameras(DefaultIntrinsics(), 4, 8);
  const auto scene = MakeSyntheticScene(truth, 400, 400, 0.3, 11);
  const auto given = PerturbCameras(truth, level.rotation_deg, level.center_m, level.hand_eye_deg,
                                    level.hand_eye_m, 21);
  const PoseRefinementResult result = RefinePosesFromTracks(given, scene.tracks, QuietOptions());
  ASSERT_EQ(result.summary.status, PoseRefinementStatus::kRefined) << result.summary.message;
  EXPECT_TRUE(result.summary.table_constraint_used);
  EXPECT_GT(result.summary.table_points, 100);

  const PoseComparison before = ComparePoses(PosesOf(given), PosesOf(truth));
  const PoseComparison after = ComparePoses(result.cam_from_world, PosesOf(truth));
  // Centres after the similarity alignment: scale is invisible to images and table alike (a
  // hand-eye shift along the optical axes of cameras all looking at one centre is exactly a scale).
  testing::ExpectRelativeErrorsShrink(before, after, 5);
  // The table plane pins tilt and height of the shared offset.
  EXPECT_LT(after.similarity_offset.tilt_deg(), 0.05);
  EXPECT_LT(after.similarity_offset.tilt_deg() * 5, before.similarity_offset.tilt_deg() + 0.05);
  EXPECT_LT(std::abs(after.similarity_offset.height_m()), 0.0005);
  EXPECT_LT(result.summary.rms_after_px, 0.6);  // noise is 0.3 px per coordinate
}

INSTANTIATE_TEST_SUITE_P(Levels, RecoverInjectedErrors,
                         ::testing::Values(ErrorLevel{0.5, 0.002, 0.25, 0.001},
                                           ErrorLevel{1.0, 0.005, 0.5, 0.0025},
                                           ErrorLevel{2.0, 0.010, 1.0, 0.005}));

TEST(RefinePosesFromTracks, WithoutTableTiltStaysAtThePrior) {
  // Only object points: the shared tilt is invisible, so the refinement cannot fix it, but the
  // relative poses still improve.
  const auto truth = StationCameras(DefaultIntrinsics(), 4, 8);
  const auto scene = MakeSyntheticScene(truth, 600, 0, 0.3, 12);
  const auto given = PerturbCameras(truth, 1.0, 0.005, 0.5, 0.0025, 22);
  const PoseRefinementResult result = RefinePosesFromTracks(given, scene.tracks, QuietOptions());
  ASSERT_EQ(result.summary.status, PoseRefinementStatus::kRefined) << result.summary.message;
  EXPECT_FALSE(result.summary.table_constraint_used);
  const PoseComparison before = ComparePoses(PosesOf(given), PosesOf(truth));
  const PoseComparison after = ComparePoses(result.cam_from_world, PosesOf(truth));
  EXPECT_LT(after.relative_rigid.rotation_mean_deg * 3, before.relative_rigid.rotation_mean_deg);
}

TEST(BundleAdjust, ExactPosesAndExactObservationsDoNotMove) {
  const auto truth = StationCameras(DefaultIntrinsics(), 4, 8);
  const auto scene = MakeSyntheticScene(truth, 200, 200, 0.0, 13);
  BundleProblem problem = testing::BundleProblemFromScene(scene, truth);
  const BundleSummary summary = BundleAdjust(BundleOptions{}, &problem);
  ASSERT_TRUE(summary.solved) << summary.message;
  EXPECT_LT(summary.final_cost, 1e-12);
  for (std::size_t i = 0; i < truth.size(); ++i) {
    EXPECT_LT(RotationAngle(problem.cameras[i].cam_from_world.rotation, truth[i].cam_from_world.rotation), 1e-9);
    EXPECT_LT((problem.cameras[i].cam_from_world.translation - truth[i].cam_from_world.translation).norm(), 1e-9);
  }
}

TEST(RefinePosesFromTracks, ExactPosesWithNoisyFeaturesAreKeptAndBarelyMove) {
  const auto truth = StationCameras(DefaultIntrinsics(), 4, 8);
  const auto scene = MakeSyntheticScene(truth, 400, 400, 0.3, 14);
  const PoseRefinementResult result = RefinePosesFromTracks(truth, scene.tracks, QuietOptions());
  EXPECT_EQ(result.summary.status, PoseRefinementStatus::kKeptAlreadyConsistent) << result.summary.message;
  EXPECT_NE(result.summary.message.find("already agree"), std::string::npos);
  for (std::size_t i = 0; i < truth.size(); ++i) {
    EXPECT_EQ(result.cam_from_world[i].rotation.coeffs(), truth[i].cam_from_world.rotation.coeffs());
    EXPECT_EQ(result.cam_from_world[i].translation, truth[i].cam_from_world.translation);
    // What the solver would have done stays within the noise (0.3 px ~ 0.02 deg at f = 800).
    EXPECT_LT(result.summary.views[i].rotation_change_deg, 0.03);
    EXPECT_LT(result.summary.views[i].center_change_m, 0.0005);
  }
}

TEST(RefinePosesFromTracks, TooFewTracksKeepInputAndSaySo) {
  const auto truth = StationCameras(DefaultIntrinsics(), 4, 8);
  auto scene = MakeSyntheticScene(truth, 12, 8, 0.3, 15);
  const auto given = PerturbCameras(truth, 1.0, 0.005, 0.0, 0.0, 23);
  const PoseRefinementResult result = RefinePosesFromTracks(given, scene.tracks, QuietOptions());
  EXPECT_EQ(result.summary.status, PoseRefinementStatus::kKeptTooFewFeatures);
  EXPECT_NE(result.summary.message.find("too few features"), std::string::npos) << result.summary.message;
  for (std::size_t i = 0; i < given.size(); ++i) {
    EXPECT_EQ(result.cam_from_world[i].rotation.coeffs(), given[i].cam_from_world.rotation.coeffs());
    EXPECT_EQ(result.cam_from_world[i].translation, given[i].cam_from_world.translation);
  }
  // No tracks at all: the same.
  const PoseRefinementResult none = RefinePosesFromTracks(given, {}, QuietOptions());
  EXPECT_EQ(none.summary.status, PoseRefinementStatus::kKeptTooFewFeatures);
}

TEST(RefinePosesFromTracks, BadInputIsAClearError) {
  const auto truth = StationCameras(DefaultIntrinsics(), 4, 8);
  const auto scene = MakeSyntheticScene(truth, 100, 100, 0.3, 16);
  auto nan_cameras = truth;
  nan_cameras[3].cam_from_world.translation.x() = std::nan("");
  try {
    RefinePosesFromTracks(nan_cameras, scene.tracks, QuietOptions());
    FAIL() << "expected fvg::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("view 3"), std::string::npos) << e.what();
  }
  auto bad_tracks = scene.tracks;
  bad_tracks[0].observations[0].view = 99;
  EXPECT_THROW(RefinePosesFromTracks(truth, bad_tracks, QuietOptions()), Error);
  PoseRefinementOptions bad_options;
  bad_options.bundle.prior_rotation_sigma_deg = 0;
  EXPECT_THROW(RefinePosesFromTracks(truth, scene.tracks, bad_options), Error);
}

}  // namespace
}  // namespace fvg
