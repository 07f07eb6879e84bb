// The poses' uncertainty from the reduced camera system, checked against the spread of the
// estimates over independent draws (linear-Gaussian regime: the posterior covariance is the
// estimator's error covariance), and views the images do not determine.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "fvg/calib/bundle_adjustment.h"
#include "fvg/calib/pose_refinement.h"
#include "fvg_test.h"
#include "synthetic_scene.h"

namespace fvg {
namespace {

using testing::kTestPi;
using testing::MakeSyntheticScene;
using testing::StationCameras;

// A pose drawn from the prior: rotation vector and centre offset Gaussian with these sigmas.
Rigid3d DrawFromPrior(const Rigid3d& cam_from_world, double rotation_sigma_rad, double center_sigma_m,
                      std::mt19937_64* rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::Vector3d v(g(*rng), g(*rng), g(*rng));
  const Eigen::Vector3d dc(g(*rng), g(*rng), g(*rng));
  const Eigen::Vector3d rv = rotation_sigma_rad * v;
  // q = q_true * Exp(rv): the prior's coordinates (rotation vector of q_prior^-1 q).
  const Eigen::Quaterniond q = cam_from_world.rotation * Eigen::Quaterniond(Eigen::AngleAxisd(rv.norm(), rv.normalized()));
  const Eigen::Vector3d center = cam_from_world.Inverse().translation + center_sigma_m * dc;
  return Rigid3d(q.normalized(), -(q.normalized() * center));
}

TEST(BundleAdjust, PosteriorCovarianceMatchesTheSpreadOverDraws) {
  const auto truth = StationCameras(DefaultIntrinsics(), 4, 8);
  const auto exact = MakeSyntheticScene(truth, 120, 120, 0.0, 41);
  BundleOptions options;
  options.loss = RobustLoss::kNone;  // the Gaussian model the covariance assumes
  options.compute_uncertainty = true;
  options.pixel_sigma = 0.5;
  const double rotation_sigma = options.prior_rotation_sigma_deg * kTestPi / 180;
  const int draws = 40;
  std::mt19937_64 rng(42);
  std::normal_distribution<double> pixel_noise(0.0, options.pixel_sigma);
  std::vector<Eigen::Matrix<double, 6, 6>> scatter(truth.size(), Eigen::Matrix<double, 6, 6>::Zero());
  std::vector<Eigen::Matrix<double, 6, 6>> predicted(truth.size());
  for (int d = 0; d < draws; ++d) {
    BundleProblem problem = testing::BundleProblemFromScene(exact, truth);
    for (auto& obs : problem.observations) obs.pixel += Eigen::Vector2d(pixel_noise(rng), pixel_noise(rng));
    for (std::size_t i = 0; i < truth.size(); ++i) {
      problem.prior_cam_from_world[i] = DrawFromPrior(truth[i].cam_from_world, rotation_sigma,
                                                      options.prior_center_sigma_m, &rng);
      problem.cameras[i].cam_from_world = problem.prior_cam_from_world[i];
    }
    const BundleSummary summary = BundleAdjust(options, &problem);
    ASSERT_TRUE(summary.solved) << summary.message;
    for (std::size_t i = 0; i < truth.size(); ++i) {
      ASSERT_TRUE(problem.uncertainty[i].computed);
      // Error in the prior's coordinates: rotation vector of q_true^-1 q, centre difference.
      const Eigen::Quaterniond delta = truth[i].cam_from_world.rotation.conjugate() * problem.cameras[i].cam_from_world.rotation;
      const Eigen::AngleAxisd aa(delta.normalized());
      Eigen::Matrix<double, 6, 1> e;
      e << aa.angle() * aa.axis(), problem.cameras[i].Center() - truth[i].Center();
      scatter[i] += e * e.transpose() / draws;
      predicted[i] = problem.uncertainty[i].covariance;
    }
  }
  for (std::size_t i = 0; i < truth.size(); ++i) {
    // Traces of the rotation and centre blocks: 40 draws give them to about +-25%.
    const double rotation_ratio = scatter[i].topLeftCorner<3, 3>().trace() / predicted[i].topLeftCorner<3, 3>().trace();
    const double center_ratio = scatter[i].bottomRightCorner<3, 3>().trace() / predicted[i].bottomRightCorner<3, 3>().trace();
    EXPECT_GT(rotation_ratio, 0.6) << "view " << i;
    EXPECT_LT(rotation_ratio, 1.6) << "view " << i;
    EXPECT_GT(center_ratio, 0.6) << "view " << i;
    EXPECT_LT(center_ratio, 1.6) << "view " << i;
  }
}

TEST(RefinePosesFromTracks, ViewsTiedToNoOtherViewAreHeldAsNotObservable) {
  // The paper's 13 stations plus two cameras that see a separate cluster of points, which only
  // they observe: their pose relative to the rest is not in the images.
  auto cameras = StationCameras(DefaultIntrinsics(), 4, 8);
  const Eigen::Vector3d far_target(2.0, 0.0, 0.0);
  cameras.push_back({DefaultIntrinsics(), LookAt(far_target + Eigen::Vector3d(-0.05, -0.4, 0.1), far_target)});
  cameras.push_back({DefaultIntrinsics(), LookAt(far_target + Eigen::Vector3d(0.05, -0.4, 0.1), far_target)});
  auto scene = MakeSyntheticScene({cameras.begin(), cameras.begin() + 13}, 300, 300, 0.2, 43);
  std::mt19937_64 rng(44);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  std::normal_distribution<double> noise(0.0, 0.2);
  for (int k = 0; k < 150; ++k) {
    const Eigen::Vector3d x = far_target + Eigen::Vector3d(u(rng), u(rng), u(rng));
    Track track;
    for (int i = 13; i < 15; ++i) {
      track.observations.push_back({i, -1, *cameras[i].ProjectWorld(x) + Eigen::Vector2d(noise(rng), noise(rng))});
    }
    scene.tracks.push_back(track);
  }
  const auto given = testing::PerturbCameras(cameras, 1.0, 0.005, 0.0, 0.0, 45);
  PoseRefinementOptions options;
  options.progress = false;
  const PoseRefinementResult result = RefinePosesFromTracks(given, scene.tracks, options);
  ASSERT_EQ(result.summary.status, PoseRefinementStatus::kRefined) << result.summary.message;
  EXPECT_EQ(result.summary.views_not_observable, 2);
  for (int i = 13; i < 15; ++i) {
    EXPECT_EQ(result.summary.views[i].status, ViewStatus::kHeldNotObservable);
    EXPECT_NE(result.summary.views[i].note.find("no track"), std::string::npos) << result.summary.views[i].note;
    EXPECT_EQ(result.cam_from_world[i].rotation.coeffs(), given[i].cam_from_world.rotation.coeffs());
    EXPECT_EQ(result.cam_from_world[i].translation, given[i].cam_from_world.translation);
  }
  for (int i = 0; i < 13; ++i) {
    EXPECT_EQ(result.summary.views[i].status, ViewStatus::kRefined) << "view " << i;
    const PoseUncertainty& u = result.summary.views[i].uncertainty;
    ASSERT_TRUE(u.computed);
    EXPECT_LT(u.prior_share, 0.25) << "view " << i;
    // Given the others, the images pin each of these poses far below the 1 deg prior.
    EXPECT_LT(u.conditional_rotation_std_deg, 0.2) << "view " << i;
    EXPECT_GE(u.rotation_std_deg, u.conditional_rotation_std_deg);
  }
}

TEST(RefinePosesFromTracks, ViewWithTooLittleEvidenceIsHeldAsNotObservable) {
  // View 5 sees only a few points near one image spot: its rotation and the orbit about that spot
  // are soft. With a strict share limit it is held; by default (0.25) it is refined.
  const auto truth = StationCameras(DefaultIntrinsics(), 4, 8);
  auto scene = MakeSyntheticScene(truth, 300, 300, 0.2, 46);
  const Eigen::Vector2d spot(320, 240);
  int kept = 0;
  for (Track& track : scene.tracks) {
    std::vector<TrackObservation> observations;
    for (const TrackObservation& o : track.observations) {
      if (o.view != 5) {
        observations.push_back(o);
      } else if ((o.pixel - spot).norm() < 60 && kept < 14) {
        observations.push_back(o);
        ++kept;
      }
    }
    track.observations = observations;
  }
  ASSERT_GE(kept, 12);
  const auto given = testing::PerturbCameras(truth, 1.0, 0.005, 0.0, 0.0, 47);
  PoseRefinementOptions options;
  options.progress = false;
  options.max_prior_share = 0.02;
  const PoseRefinementResult strict = RefinePosesFromTracks(given, scene.tracks, options);
  ASSERT_EQ(strict.summary.status, PoseRefinementStatus::kRefined) << strict.summary.message;
  EXPECT_EQ(strict.summary.views[5].status, ViewStatus::kHeldNotObservable);
  EXPECT_GT(strict.summary.views[5].uncertainty.prior_share, 0.02);
  EXPECT_NE(strict.summary.views[5].note.find("prior variance"), std::string::npos) << strict.summary.views[5].note;
  EXPECT_EQ(strict.cam_from_world[5].translation, given[5].cam_from_world.translation);
  // The well-observed views pass the same strict limit.
  int refined = 0;
  for (const auto& v : strict.summary.views) refined += v.status == ViewStatus::kRefined ? 1 : 0;
  EXPECT_GE(refined, 10);
}

}  // namespace
}  // namespace fvg
