// Two parts of the refinement model that the paper's 13 stations need, against independent truth:
// - the shared camera-frame hand-eye block of the bundle adjustment (synthetic tracks with a
//   known injected offset E: cam_true = E * cam_given);
// - the affine (ECC) re-location of track observations (a textured plane rendered exactly by
//   homographies: the true correspondence of a pixel is known in closed form).
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <opencv2/imgproc.hpp>

#include "fvg/calib/bundle_adjustment.h"
#include "fvg/calib/features.h"
#include "fvg/calib/pose_errors.h"
#include "fvg/calib/tracks.h"
#include "fvg/core/error.h"
#include "synthetic_scene.h"
#include "textured_plane.h"

namespace fvg {
namespace {

using testing::MakeSyntheticScene;
using testing::PosesOf;
using testing::StationCameras;
using testing::Median;

constexpr double kDeg = testing::kTestPi / 180.0;


// Given poses with only a shared camera-frame offset E (cam_true = E * cam_given) and optional
// independent per-view errors applied on top.
std::vector<Camera> WithHandEye(const std::vector<Camera>& truth, const Rigid3d& cam_true_from_cam_given,
                                double per_view_deg, double per_view_m, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Camera> given;
  for (const Camera& c : truth) {
    Rigid3d cam_from_world = cam_true_from_cam_given.Inverse() * c.cam_from_world;
    Rigid3d world_from_cam = cam_from_world.Inverse();
    world_from_cam.rotation =
        (world_from_cam.rotation * Eigen::Quaterniond(Eigen::AngleAxisd(per_view_deg * kDeg, testing::RandomUnit(&rng))))
            .normalized();
    world_from_cam.translation += per_view_m * testing::RandomUnit(&rng);
    given.push_back({c.intrinsics, world_from_cam.Inverse()});
  }
  return given;
}

const Rigid3d kInjectedHandEye(Eigen::Quaterniond(Eigen::AngleAxisd(1.0 * kDeg, Eigen::Vector3d(1, -2, 0.5).normalized())),
                               Eigen::Vector3d(0.003, -0.002, 0.004));

TEST(HandEyeBundle, SharedCameraFrameOffsetIsRecoveredExactlyFromExactTracks) {
  // Exact observations and a pure hand-eye error: H = E, P_i = given is a zero-cost solution
  // and (with poses that vary and the table plane) the only one, so it must be found.
  const auto truth = StationCameras(DefaultIntrinsics(), 4, 8);
  const auto scene = MakeSyntheticScene(truth, 300, 300, 0.0, 41);
  const auto given = WithHandEye(truth, kInjectedHandEye, 0.0, 0.0, 1);
  BundleProblem problem = testing::BundleProblemFromScene(scene, given);
  BundleOptions options;
  options.estimate_hand_eye = true;
  options.hand_eye_prior_rotation_deg = 0;  // no prior: the images alone
  options.hand_eye_prior_translation_m = 0;
  const BundleSummary summary = BundleAdjust(options, &problem);
  ASSERT_TRUE(summary.solved) << summary.message;
  std::cout << "[ info ] hand-eye error (exact tracks): "
            << RotationAngle(problem.hand_eye.rotation, kInjectedHandEye.rotation) / kDeg << " deg, "
            << (problem.hand_eye.translation - kInjectedHandEye.translation).norm() * 1e3 << " mm\n";
  EXPECT_LT(RotationAngle(problem.hand_eye.rotation, kInjectedHandEye.rotation) / kDeg, 1e-4);
  EXPECT_LT((problem.hand_eye.translation - kInjectedHandEye.translation).norm(), 1e-6);
  const PoseComparison after = ComparePoses(PosesOf(problem.cameras), PosesOf(truth));
  EXPECT_LT(after.absolute.rotation_max_deg, 1e-4);
  EXPECT_LT(after.absolute.center_max_m, 1e-6);

  // Without the block, the same problem keeps most of the offset (the priors hold it).
  BundleProblem plain = testing::BundleProblemFromScene(scene, given);
  ASSERT_TRUE(BundleAdjust(BundleOptions{}, &plain).solved);
  EXPECT_GT(ComparePoses(PosesOf(plain.cameras), PosesOf(truth)).absolute.rotation_mean_deg, 0.1);
}

TEST(HandEyeBundle, RotationOfTheOffsetIsRecoveredUnderPerViewErrorsAndNoise) {
  // Robot-like: per-view errors 0.3 deg / 1 mm on top of E, 0.2 px noise. The rotation of E
  // is determined by the spread of the per-view priors: to ~0.3 deg / sqrt(13) per axis; the
  // tolerance is 0.25 deg (of 1 deg injected). Its translation is nearly unobservable for
  // cameras that all look at one point from one distance (along the axes it is a scale, across
  // them an orbit about the centre), so only a bound is checked, with the default weak prior.
  const auto truth = StationCameras(DefaultIntrinsics(), 4, 8);
  const auto scene = MakeSyntheticScene(truth, 400, 400, 0.2, 42);
  const auto given = WithHandEye(truth, kInjectedHandEye, 0.3, 0.001, 2);
  BundleProblem problem = testing::BundleProblemFromScene(scene, given);
  BundleOptions options;
  options.estimate_hand_eye = true;
  const BundleSummary summary = BundleAdjust(options, &problem);
  ASSERT_TRUE(summary.solved) << summary.message;
  const double rotation_error_deg = RotationAngle(problem.hand_eye.rotation, kInjectedHandEye.rotation) / kDeg;
  std::cout << "[ info ] hand-eye rotation error (noisy): " << rotation_error_deg << " deg, translation "
            << problem.hand_eye.translation.norm() * 1e3 << " mm (injected "
            << kInjectedHandEye.translation.norm() * 1e3 << " mm)\n";
  EXPECT_LT(rotation_error_deg, 0.25) << "estimated "
                                      << RotationAngle(Eigen::Quaterniond::Identity(), problem.hand_eye.rotation) / kDeg
                                      << " deg";
  EXPECT_LT(problem.hand_eye.translation.norm(), 0.05);
  // Held (fixed) cameras do not move with H: the same problem with view 3 held.
  BundleProblem held = testing::BundleProblemFromScene(scene, given);
  held.camera_fixed.assign(truth.size(), false);
  held.camera_fixed[3] = true;
  ASSERT_TRUE(BundleAdjust(options, &held).solved);
  EXPECT_EQ(held.cameras[3].cam_from_world.rotation.coeffs(), given[3].cam_from_world.rotation.coeffs());
  EXPECT_EQ(held.cameras[3].cam_from_world.translation, given[3].cam_from_world.translation);
}

// --- keypoint re-location on an exactly rendered textured plane -------------------------------

// Where the table point seen at `pixel` in camera a appears in camera b (exact, by homography).
Eigen::Vector2d Transfer(const Camera& a, const Camera& b, const Eigen::Vector2d& pixel) {
  const Eigen::Matrix3d b_from_a = testing::ImageFromTexture(b) * testing::ImageFromTexture(a).inverse();
  const Eigen::Vector3d h = b_from_a * Eigen::Vector3d(pixel.x(), pixel.y(), 1.0);
  return h.head<2>() / h.z();
}

TEST(RefineTrackKeypoints, ObservationsMoveOntoTheReferenceSurfacePoint) {
  // Two views of a blob-textured plane 35 deg apart in elevation (foreshortening differs).
  const CameraIntrinsics intrinsics = DefaultIntrinsics(320, 240, 300);
  const Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  const std::vector<Camera> cameras = {
      {intrinsics, LookAt(centre + Eigen::Vector3d(0, 0, 0.4), centre)},
      {intrinsics, LookAt(centre + 0.4 * Eigen::Vector3d(std::sin(35 * kDeg), 0, std::cos(35 * kDeg)), centre)}};
  const cv::Mat texture = testing::BlobTexture(5, 4.0);
  std::vector<cv::Mat> images;
  std::vector<ViewFeatures> features;
  FeatureOptions feature_options;
  feature_options.max_features_per_view = 800;
  for (const Camera& c : cameras) {
    images.push_back(testing::RenderTexturedPlane(texture, c));
    features.push_back(DetectFeatures(images.back(), feature_options));
  }
  const std::vector<PairMatches> matches = MatchOverlappingPairs(features, cameras, MatchOptions{});
  ASSERT_EQ(matches.size(), 1u);
  std::vector<Track> tracks = BuildTracks(features, matches, 2);
  ASSERT_GT(tracks.size(), 50u);
  const std::vector<Track> raw = tracks;
  const KeypointRefinementStats stats = RefineTrackKeypoints(images, features, KeypointRefinementOptions{}, &tracks);
  EXPECT_GT(stats.refined, static_cast<int>(0.7 * tracks.size())) << stats.refined << " of " << tracks.size();

  // For each track the unchanged observation is the reference; the other one's error is its
  // distance to the exact transfer of the reference pixel.
  std::vector<double> before, after;
  for (std::size_t t = 0; t < tracks.size(); ++t) {
    ASSERT_EQ(tracks[t].observations.size(), 2u);
    for (int k = 0; k < 2; ++k) {
      const TrackObservation& ref = tracks[t].observations[k];
      const TrackObservation& other = tracks[t].observations[1 - k];
      if (ref.pixel != raw[t].observations[k].pixel) continue;            // moved: not the reference
      if (other.pixel == raw[t].observations[1 - k].pixel) continue;      // neither moved (rejected)
      const Eigen::Vector2d exact = Transfer(cameras[ref.view], cameras[other.view], ref.pixel);
      before.push_back((raw[t].observations[1 - k].pixel - exact).norm());
      after.push_back((other.pixel - exact).norm());
      break;
    }
  }
  ASSERT_GT(after.size(), 30u);
  const double median_before = Median(before), median_after = Median(after);
  std::cout << "[ info ] transfer error median " << median_before << " -> " << median_after << " px over "
            << after.size() << " tracks\n";
  EXPECT_LT(median_after, 0.1) << "median error after " << median_after << " px (before " << median_before << ")";
  EXPECT_LT(median_after * 2, median_before) << "before " << median_before << " after " << median_after;

  // Bad options are an error; disabled leaves the tracks alone.
  KeypointRefinementOptions bad;
  bad.min_correlation = 1.5;
  EXPECT_THROW(RefineTrackKeypoints(images, features, bad, &tracks), Error);
  KeypointRefinementOptions off;
  off.enabled = false;
  std::vector<Track> untouched = raw;
  EXPECT_EQ(RefineTrackKeypoints(images, features, off, &untouched).refined, 0);
  EXPECT_EQ(untouched[0].observations[0].pixel, raw[0].observations[0].pixel);
}

}  // namespace
}  // namespace fvg
