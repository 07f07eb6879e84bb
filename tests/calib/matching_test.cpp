// Features and matching: SIFT keypoint positions against blobs placed at known sub-pixel
// positions (both first octaves), the pairs the given poses select, and the guided pass on
// texture that repeats (checked against the exact homography of a rendered plane).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "fvg/calib/features.h"
#include "fvg_test.h"
#include "synthetic_scene.h"
#include "textured_plane.h"

namespace fvg {
namespace {

using testing::kTestPi;
using testing::Median;

TEST(DetectFeatures, BlobsAreLocatedAtTheirCentresWithEitherFirstOctave) {
  // Dark Gaussian blobs (sigma 3 px) at random sub-pixel centres on a bright image, rendered
  // analytically per pixel (pixel (0, 0) is the centre of the first pixel).
  const int width = 400, height = 300;
  std::mt19937_64 rng(51);
  std::uniform_real_distribution<double> ux(20, width - 20), uy(20, height - 20);
  std::vector<Eigen::Vector2d> centres;
  while (centres.size() < 60) {
    const Eigen::Vector2d c(ux(rng), uy(rng));
    bool apart = true;
    for (const auto& o : centres) apart = apart && (o - c).norm() > 30;
    if (apart) centres.push_back(c);
  }
  cv::Mat image(height, width, CV_32F, cv::Scalar(220));
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      for (const auto& c : centres) {
        const double d2 = (Eigen::Vector2d(u, v) - c).squaredNorm();
        if (d2 < 400) image.at<float>(v, u) -= static_cast<float>(180 * std::exp(-d2 / (2 * 9.0)));
      }
    }
  }
  cv::Mat image8;
  image.convertTo(image8, CV_8U);
  for (const int octave : {-1, 0}) {
    FeatureOptions options;
    options.sift_first_octave = octave;
    const ViewFeatures features = DetectFeatures(image8, options);
    std::vector<double> dx, dy, error;
    for (const auto& c : centres) {
      double best = 1e9;
      Eigen::Vector2d nearest;
      for (const auto& k : features.keypoints) {
        if ((k - c).norm() < best) {
          best = (k - c).norm();
          nearest = k;
        }
      }
      if (best > 2.0) continue;
      dx.push_back(nearest.x() - c.x());
      dy.push_back(nearest.y() - c.y());
      error.push_back(best);
    }
    ASSERT_GT(error.size(), 50u) << "octave " << octave;
    // OpenCV's doubling puts raw keypoints 0.25 px off; DetectFeatures corrects it.
    EXPECT_LT(std::abs(Median(dx)), 0.05) << "octave " << octave;
    EXPECT_LT(std::abs(Median(dy)), 0.05) << "octave " << octave;
    EXPECT_LT(Median(error), 0.1) << "octave " << octave;
  }
}

TEST(SelectViewPairs, PairsThatOverlapUpToTheCap) {
  const auto cameras = testing::StationCameras(DefaultIntrinsics(), 4, 8);
  MatchOptions options;
  const std::vector<ViewPair> pairs = SelectViewPairs(cameras, options);
  auto has = [&](int a, int b) {
    return std::any_of(pairs.begin(), pairs.end(), [&](const ViewPair& p) {
      return (p.view_a == a && p.view_b == b) || (p.view_a == b && p.view_b == a);
    });
  };
  // Top view with the 45 degree ring, ring neighbours; the top view and the 80 degree ring are
  // farther apart than 70 degrees.
  for (int i = 1; i <= 4; ++i) EXPECT_TRUE(has(0, i)) << i;
  for (int i = 5; i <= 12; ++i) EXPECT_FALSE(has(0, i)) << i;
  EXPECT_TRUE(has(5, 6));
  for (const ViewPair& p : pairs) {
    EXPECT_LE(p.angle_deg, options.max_pair_angle_deg);
    EXPECT_GE(p.overlap, options.min_pair_overlap);
  }
  // The cap keeps each view's closest partners.
  options.max_pairs_per_view = 2;
  const std::vector<ViewPair> capped = SelectViewPairs(cameras, options);
  EXPECT_LT(capped.size(), pairs.size());
  std::vector<int> partners(cameras.size(), 0);
  for (const ViewPair& p : capped) {
    ++partners[p.view_a];
    ++partners[p.view_b];
  }
  for (std::size_t i = 0; i < cameras.size(); ++i) EXPECT_GE(partners[i], 2) << "view " << i;

  // Two cameras side by side looking away from each other see nothing in common.
  std::vector<Camera> apart = cameras;
  apart.push_back({DefaultIntrinsics(), LookAt(Eigen::Vector3d(1.0, 0, 0.1), Eigen::Vector3d(2.0, 0, 0.1))});
  const std::vector<ViewPair> with_apart = SelectViewPairs(apart, MatchOptions{});
  for (const ViewPair& p : with_apart) EXPECT_NE(p.view_b, 13) << p.view_a;
}

TEST(MatchViewPairs, GuidedPassMatchesRepeatedTextureCorrectly) {
  // A plane whose texture repeats vertically (the same tile stacked 4 times) seen by two
  // cameras side by side: the epipolar lines run across the repetition, so the guided pass can
  // tell the copies apart where the global ratio test cannot.
  const cv::Mat unique = testing::BlobTexture(52, 4.0);
  cv::Mat texture = unique.clone();
  const int tile = testing::kTextureSize / 4;
  for (int k = 1; k < 4; ++k) {
    unique(cv::Rect(0, 0, testing::kTextureSize / 2, tile))
        .copyTo(texture(cv::Rect(0, k * tile, testing::kTextureSize / 2, tile)));
  }
  const CameraIntrinsics intrinsics = DefaultIntrinsics(320, 240, 300);
  const Eigen::Vector3d target(0, 0, 0);
  const std::vector<Camera> cameras = {{intrinsics, LookAt(Eigen::Vector3d(-0.04, -0.01, 0.35), target, Eigen::Vector3d::UnitY())},
                                       {intrinsics, LookAt(Eigen::Vector3d(0.04, -0.01, 0.35), target, Eigen::Vector3d::UnitY())}};
  std::vector<cv::Mat> images;
  for (const Camera& c : cameras) images.push_back(testing::RenderTexturedPlane(texture, c));
  const std::vector<ViewFeatures> features = DetectViewFeatures(images, {}, FeatureOptions{}, -1.0);
  const std::vector<ViewPair> pairs = SelectViewPairs(cameras, MatchOptions{});
  ASSERT_EQ(pairs.size(), 1u);
  MatchOptions unguided;
  unguided.guided_threshold_px = 0;
  const std::vector<PairMatches> plain = MatchViewPairs(features, cameras, pairs, unguided);
  const std::vector<PairMatches> guided = MatchViewPairs(features, cameras, pairs, MatchOptions{});
  ASSERT_EQ(plain.size(), 1u);
  ASSERT_EQ(guided.size(), 1u);
  EXPECT_GT(guided[0].matches.size(), plain[0].matches.size() * 5 / 4)
      << guided[0].matches.size() << " guided, " << plain[0].matches.size() << " unguided";
  // Every verified match is where the exact homography puts it.
  const Eigen::Matrix3d b_from_a =
      testing::ImageFromTexture(cameras[1]) * testing::ImageFromTexture(cameras[0]).inverse();
  int wrong = 0;
  for (const auto& [ia, ib] : guided[0].matches) {
    const Eigen::Vector2d& pa = features[0].keypoints[ia];
    const Eigen::Vector3d h = b_from_a * Eigen::Vector3d(pa.x(), pa.y(), 1.0);
    if ((h.head<2>() / h.z() - features[1].keypoints[ib]).norm() > 2.0) ++wrong;
  }
  EXPECT_LE(wrong, static_cast<int>(guided[0].matches.size()) / 100) << wrong << " of " << guided[0].matches.size();
}

}  // namespace
}  // namespace fvg
