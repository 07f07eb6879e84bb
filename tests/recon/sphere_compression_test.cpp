#include "fvg/recon/sphere_compression.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "analytic_scene.h"
#include "fvg/core/error.h"
#include "fvg/recon/sphere_grid.h"
#include "scene_fixture.h"

namespace fvg {
namespace {

using testing::AnalyticScene;
using testing::MakeScene;

// Pixel-equivalent deviation of a point from a sphere's visual hull boundary: per view the
// angle between the point's ray and the tangent cone (exact), times the focal length; the
// hull is the intersection of the cones, so the point's deviation is the largest of them
// (negative: inside every cone, the binding cone's margin).
double SphereHullDeviationPx(const std::vector<Camera>& cams, const Eigen::Vector3d& S, double R,
                             const Eigen::Vector3d& p, const std::vector<bool>& use = {}) {
  double worst = -1e9;
  for (std::size_t v = 0; v < cams.size(); ++v) {
    if (!use.empty() && !use[v]) continue;
    const Eigen::Vector3d C = cams[v].Center();
    const double alpha = std::asin(R / (S - C).norm());
    const double theta = std::acos(std::clamp((p - C).normalized().dot((S - C).normalized()), -1.0, 1.0));
    worst = std::max(worst, (theta - alpha) * testing::FocalPx(cams[v]));
  }
  return worst;
}

SphereCompressionOptions Options(CompressionMode mode, int n, double tol) {
  SphereCompressionOptions o;
  o.mode = mode;
  o.grid_resolution = n;
  o.tolerance_px = tol;
  return o;
}

class SphereScene : public ::testing::TestWithParam<CompressionMode> {};

TEST_P(SphereScene, EveryPointFixedOnTheVisualHull) {
  const Eigen::Vector3d S(0.006, -0.004, 0.05);
  const double R = 0.05;
  // Anti-aliased (coverage) masks: the outline is known to ~0.07 px, so the test measures the
  // method's own tolerance (0.25 px) against the exact visual hull.
  const AnalyticScene scene =
      MakeScene(testing::MakeSphere(S, R).AsHit(), Eigen::Vector3d(0, 0, 0.05), 320, 240, 400, 0.5, true);
  SphereCompression sc(scene.hull, scene.sphere.center, scene.sphere.radius, Options(GetParam(), 16, 0.25));
  int snapshots = 0;
  int last_iteration = -1;
  const SphereCompressionSummary summary = sc.Run([&](std::shared_ptr<const SurfaceSnapshot> s) {
    ++snapshots;
    EXPECT_GE(s->iteration, last_iteration);
    last_iteration = s->iteration;
    EXPECT_EQ(s->topology.get(), sc.Topology().get());  // shared, not copied
  });
  EXPECT_EQ(summary.termination, CompressionTermination::kAllFixedOrLost) << summary.message;
  EXPECT_EQ(summary.points_lost, 0u);
  EXPECT_EQ(summary.points_fixed, summary.points_total);
  EXPECT_EQ(summary.points_total, 6u * 16 * 16);
  EXPECT_GE(snapshots, summary.iterations + 1);
  const auto final = sc.Snapshot();
  EXPECT_TRUE(final->final);
  double worst = 0;
  for (std::size_t i = 0; i < final->positions.size(); ++i) {
    const double dev = SphereHullDeviationPx(scene.cameras, S, R, final->positions[i]);
    worst = std::max(worst, std::abs(dev));
    EXPECT_LE(std::abs(dev), 0.5) << "point " << i;
    // Grid normals on a (near-)sphere point roughly outward from the object's centre.
    EXPECT_GT(final->normals[i].dot((final->positions[i] - S).normalized()), 0.8) << "point " << i;
  }
  RecordProperty("worst_deviation_px", std::to_string(worst));
}

TEST_P(SphereScene, EllipsoidPointsOnTheVisualHull) {
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 0.5).normalized()).toRotationMatrix();
  const testing::Ellipsoid e(Eigen::Vector3d(0, 0.005, 0.045), rot * Eigen::Vector3d(0.06, 0.04, 0.03).asDiagonal());
  const AnalyticScene scene = MakeScene(e.AsHit(), Eigen::Vector3d(0, 0, 0.05), 320, 240, 400, 0.5, true);
  SphereCompression sc(scene.hull, scene.sphere.center, scene.sphere.radius, Options(GetParam(), 8, 0.25));
  const auto summary = sc.Run();
  EXPECT_EQ(summary.points_lost, 0u);
  EXPECT_EQ(summary.points_fixed, summary.points_total);
  const auto final = sc.Snapshot();
  const auto hit = e.AsHit();
  for (std::size_t i = 0; i < final->positions.size(); ++i) {
    double worst = -1e9;
    for (const Camera& cam : scene.cameras) {
      const Eigen::Vector3d C = cam.Center();
      const double angle = testing::SignedConeAngle(hit, C, (final->positions[i] - C).normalized(), 4.0 / 400);
      worst = std::max(worst, angle * testing::FocalPx(cam));
    }
    EXPECT_LE(std::abs(worst), 0.5) << "point " << i;
  }
}

TEST_P(SphereScene, BinaryMasksWithinTheirQuantisation) {
  // Binary masks (what fvg-silhouettes writes): the outline is uncertain by up to ~0.5 px where
  // it runs along pixel rows; the points stay within tolerance + that.
  const Eigen::Vector3d S(0.0, 0.003, 0.05);
  const double R = 0.05;
  const AnalyticScene scene = MakeScene(testing::MakeSphere(S, R).AsHit(), Eigen::Vector3d(0, 0, 0.05));
  SphereCompression sc(scene.hull, scene.sphere.center, scene.sphere.radius, Options(GetParam(), 12, 0.25));
  const auto summary = sc.Run();
  EXPECT_EQ(summary.points_fixed, summary.points_total);
  for (const auto& p : sc.Positions()) EXPECT_LE(std::abs(SphereHullDeviationPx(scene.cameras, S, R, p)), 0.75);
}

INSTANTIATE_TEST_SUITE_P(Modes, SphereScene, ::testing::Values(CompressionMode::kFast, CompressionMode::kPaper),
                         [](const auto& info) { return info.param == CompressionMode::kFast ? "fast" : "paper"; });

// The table the object stands on (VisualHullTestOptions::support_plane) cuts the hull: a sphere
// from z = 0 to 0.1 m cut at z = 0.02 m. Every point ends on the cut hull's boundary: on the
// sphere's cones (within tolerance in pixels) or on the plane (within tolerance along its ray),
// never below the plane.
TEST_P(SphereScene, SupportPlaneCutsTheHull) {
  const Eigen::Vector3d S(0.006, -0.004, 0.05);
  const double R = 0.05, plane_z = 0.02, tol = 0.25;
  AnalyticScene scene =
      MakeScene(testing::MakeSphere(S, R).AsHit(), Eigen::Vector3d(0, 0, 0.05), 320, 240, 400, 0.5, true);
  VisualHullTestOptions cut = scene.hull->options();
  cut.support_plane = Eigen::Vector4d(0, 0, 1, -plane_z);
  auto hull = std::make_shared<const VisualHullTest>(scene.cameras, scene.masks, cut);
  SphereCompression sc(hull, scene.sphere.center, scene.sphere.radius, Options(GetParam(), 16, tol));
  const auto summary = sc.Run();
  EXPECT_EQ(summary.termination, CompressionTermination::kAllFixedOrLost) << summary.message;
  EXPECT_EQ(summary.points_fixed, summary.points_total);
  const auto& dirs = sc.Topology()->directions;
  int on_plane = 0;
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    const Eigen::Vector3d& p = sc.Positions()[i];
    EXPECT_GE(p.z(), plane_z - 1e-12) << "point " << i;
    const double dev = SphereHullDeviationPx(scene.cameras, S, R, p);
    EXPECT_LE(dev, 0.5) << "point " << i;  // inside the uncut hull (up to tolerance)
    // Distance to the plane along the ray, in the ray's pixel-equivalents.
    const double ppm = hull->PixelsPerMetre(p, dirs[i]);
    const double plane_px = dirs[i].z() < 0 ? (p.z() - plane_z) / -dirs[i].z() * ppm : 1e9;
    EXPECT_LE(std::min(std::abs(dev), plane_px), 2 * tol * 1.1) << "point " << i;
    if (plane_px <= 2 * tol * 1.1 && dev < -1.0) ++on_plane;
  }
  // Rays through the cut disc (radius 0.04 m at 0.03 m below the centre): about a fifth.
  EXPECT_GT(on_plane, static_cast<int>(dirs.size() / 10));
}

// Under `ignore` a point that only views seeing it inside their silhouette see is inside, so a
// sphere larger than the verified one reaches regions no view carves (below the object, where the
// side views do not look): its rays stop there, far from the object. The verified sphere as the
// hull's bounding ball carves them: the surface is the one the verified sphere gives.
TEST_P(SphereScene, BoundingBallCarvesWhatAnEnlargedSphereReaches) {
  const Eigen::Vector3d S(0.004, -0.003, 0.05);
  const double R = 0.05, tol = 0.25, big = 0.3;
  const AnalyticScene scene = MakeScene(testing::MakeSphere(S, R).AsHit(), Eigen::Vector3d(0, 0, 0.05));
  const Eigen::Vector3d c = scene.sphere.center;
  const double verified = scene.sphere.radius;
  ASSERT_LT(verified, 0.1);
  auto far_points = [&](const SphereCompression& sc) {
    int n = 0;
    for (std::size_t i = 0; i < sc.Positions().size(); ++i)
      if (sc.States()[i] == PointState::kFixed && (sc.Positions()[i] - c).norm() > verified) ++n;
    return n;
  };
  SphereCompression loose(scene.hull, c, big, Options(GetParam(), 12, tol));
  loose.Run();
  ASSERT_GT(far_points(loose), 0) << "the scene no longer shows what the ball is for";

  VisualHullTestOptions bounded_options = scene.hull->options();
  bounded_options.bounding_ball = VisualHullTestOptions::Ball{c, verified};
  auto bounded_hull = std::make_shared<const VisualHullTest>(scene.cameras, scene.masks, bounded_options);
  EXPECT_FALSE(bounded_hull->Contains(c + Eigen::Vector3d(0, 0, -1.01 * verified)));
  SphereCompression bounded(bounded_hull, c, big, Options(GetParam(), 12, tol));
  const auto summary = bounded.Run();
  EXPECT_EQ(summary.points_fixed, summary.points_total) << summary.message;
  EXPECT_EQ(far_points(bounded), 0);
  SphereCompression reference(scene.hull, c, verified, Options(GetParam(), 12, tol));
  reference.Run();
  const auto& dirs = bounded.Topology()->directions;
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    // (binary masks: within tolerance + their quantisation, as in BinaryMasksWithinTheirQuantisation)
    EXPECT_LE(std::abs(SphereHullDeviationPx(scene.cameras, S, R, bounded.Positions()[i])), 0.75) << "point " << i;
    const double ppm = scene.hull->PixelsPerMetre(bounded.Positions()[i], dirs[i]);
    EXPECT_LE(std::abs(bounded.Distances()[i] - reference.Distances()[i]) * ppm, 2 * tol * 1.1) << "point " << i;
  }
}

TEST(SphereCompression, BothMethodsAgreePointByPoint) {
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix();
  const testing::Ellipsoid e(Eigen::Vector3d(0.004, 0, 0.05), rot * Eigen::Vector3d(0.055, 0.035, 0.04).asDiagonal());
  const AnalyticScene scene = MakeScene(e.AsHit(), Eigen::Vector3d(0, 0, 0.05), 320, 240, 400, 0.5, true);
  const double tol = 0.3;
  SphereCompression fast(scene.hull, scene.sphere.center, scene.sphere.radius, Options(CompressionMode::kFast, 16, tol));
  SphereCompression paper(scene.hull, scene.sphere.center, scene.sphere.radius,
                          Options(CompressionMode::kPaper, 16, tol));
  fast.Run();
  paper.Run();
  ASSERT_EQ(fast.Summary().points_fixed, fast.Summary().points_total);
  ASSERT_EQ(paper.Summary().points_fixed, paper.Summary().points_total);
  const auto& dirs = fast.Topology()->directions;
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    const double ppm = scene.hull->PixelsPerMetre(fast.Positions()[i], dirs[i]);
    // Each is within tol of the ray's first crossing (in the largest image speed along the ray).
    EXPECT_LE(std::abs(fast.Distances()[i] - paper.Distances()[i]) * ppm, 2 * tol * 1.1) << "point " << i;
  }
}

TEST(SphereCompression, TorusLosesPointsThroughItsHoleAndEnds) {
  // Mug/bowl-like: the centre of mass lies in the cavity (the hole), outside the material.
  const testing::Torus torus{Eigen::Vector3d(0, 0, 0.03), 0.045, 0.015};
  const AnalyticScene scene = MakeScene(torus.AsHit(), Eigen::Vector3d(0, 0, 0.03), 240, 180, 300);
  EXPECT_GT(torus.DistanceToCore(scene.center), torus.r);
  for (CompressionMode mode : {CompressionMode::kFast, CompressionMode::kPaper}) {
    SphereCompression sc(scene.hull, scene.sphere.center, scene.sphere.radius, Options(mode, 12, 0.5));
    const auto summary = sc.Run();
    EXPECT_EQ(summary.termination, CompressionTermination::kAllFixedOrLost) << ToString(mode);
    EXPECT_GT(summary.points_lost, 0u) << ToString(mode);
    // Only directions within ~20 degrees of the torus plane meet the tube itself; the visual
    // hull is larger, so about 3/4 of the points are fixed.
    EXPECT_GT(summary.points_fixed, summary.points_total / 3) << ToString(mode);
    EXPECT_EQ(summary.points_fixed + summary.points_lost, summary.points_total);
    // Lost points are those whose ray runs through the hole: along the axis from above/below.
    const auto& dirs = sc.Topology()->directions;
    for (std::size_t i = 0; i < dirs.size(); ++i) {
      if (std::abs(dirs[i].z()) > 0.995) {
        EXPECT_EQ(sc.States()[i], PointState::kLost) << ToString(mode) << " point " << i;
      }
      if (std::abs(dirs[i].z()) < 0.1) {
        EXPECT_EQ(sc.States()[i], PointState::kFixed) << ToString(mode) << " point " << i;
      }
    }
  }
}

// Fast-mode fixed points against the first inside sample of a dense march (0.05 px-equivalent)
// with VisualHullTest::Contains from the sphere inward: the certified jumps (polar tables,
// distance-field steps) must never jump over the first entry into the hull. Returns the number
// of rays checked.
int ExpectFirstCrossings(const std::shared_ptr<VisualHullTest>& hull, const Eigen::Vector3d& c, double radius,
                         double tol, const std::string& label) {
  SphereCompression sc(hull, c, radius, Options(CompressionMode::kFast, 10, tol));
  sc.Run();
  const auto& dirs = sc.Topology()->directions;
  int checked = 0;
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    double first = -1.0;  // distance from c of the first inside sample
    double t = radius;
    while (t > 0.0) {
      const Eigen::Vector3d p = c + t * dirs[i];
      if (hull->Contains(p)) {
        first = t;
        break;
      }
      t -= 0.05 / hull->PixelsPerMetre(p, -dirs[i]);
    }
    if (first < 0.0) {
      EXPECT_EQ(sc.States()[i], PointState::kLost) << label << " point " << i;
      continue;
    }
    // Documented limit: uncertified steps (2 * tolerance) may step over hull slivers thinner
    // than that along the ray; only rays whose first inside run is thicker are checked.
    double t2 = first;
    while (t2 > 0 && hull->Contains(c + t2 * dirs[i])) t2 -= 0.05 / hull->PixelsPerMetre(c + t2 * dirs[i], -dirs[i]);
    if ((first - t2) * hull->PixelsPerMetre(c + first * dirs[i], dirs[i]) < 2.5 * tol) continue;
    EXPECT_EQ(sc.States()[i], PointState::kFixed) << label << " point " << i;
    const double ppm = hull->PixelsPerMetre(c + first * dirs[i], dirs[i]);
    EXPECT_LE(std::abs(sc.Distances()[i] - first) * ppm, tol + 0.1) << label << " point " << i;
    ++checked;
  }
  return checked;
}

// On a non-convex hull (torus: rays that cross it twice, rays through the hole).
TEST(SphereCompression, FastModeFindsTheFirstCrossingAlongEachRay) {
  const testing::Torus torus{Eigen::Vector3d(0.003, -0.002, 0.03), 0.045, 0.015};
  const AnalyticScene scene = MakeScene(torus.AsHit(), Eigen::Vector3d(0, 0, 0.03), 240, 180, 300);
  const int rays = 6 * 10 * 10;
  EXPECT_GT(ExpectFirstCrossings(scene.hull, scene.sphere.center, scene.sphere.radius, 0.5, "sub-pixel"), rays / 3);
  // The nearest-pixel boundary has its own polar tables (outline pixels instead of sub-cells).
  VisualHullTestOptions pixel;
  pixel.boundary = SilhouetteBoundary::kPixel;
  auto pixel_hull = std::make_shared<VisualHullTest>(scene.cameras, scene.masks, pixel);
  EXPECT_GT(ExpectFirstCrossings(pixel_hull, scene.sphere.center, scene.sphere.radius, 0.5, "pixel"), rays / 3);
}

// Silhouettes cut by the image border (cameras close to a large torus): the tables certify
// nothing near the border, and what lies outside an image follows the policy.
TEST(SphereCompression, FastModeFindsTheFirstCrossingWhereViewsAreCut) {
  const testing::Torus torus{Eigen::Vector3d(0.002, 0.001, 0.03), 0.07, 0.02};
  const Eigen::Vector3d target(0, 0, 0.03);
  const std::vector<Camera> cameras = testing::PaperStations(target, 0.2, 160, 120, 150);
  std::vector<cv::Mat> masks;
  int cut = 0;
  for (const Camera& cam : cameras) {
    masks.push_back(testing::RasteriseMask(cam, torus.AsHit()));
    const cv::Mat& m = masks.back();
    cut += cv::countNonZero(m.row(0)) + cv::countNonZero(m.row(m.rows - 1)) + cv::countNonZero(m.col(0)) +
                   cv::countNonZero(m.col(m.cols - 1)) > 0;
  }
  ASSERT_GE(cut, 3) << "the scene should cut some silhouettes";
  for (OutsideImagePolicy policy : {OutsideImagePolicy::kInside, OutsideImagePolicy::kIgnoreView}) {
    VisualHullTestOptions options;
    options.outside_image = policy;
    auto hull = std::make_shared<VisualHullTest>(cameras, masks, options);
    EXPECT_GT(ExpectFirstCrossings(hull, target, 0.1, 0.5, ToString(policy)), 6 * 10 * 10 / 4) << ToString(policy);
  }
}

// Rays solved a chunk per iteration: one snapshot per chunk, same result as one pass.
TEST(SphereCompression, FastModePublishesChunksOfRays) {
  const Eigen::Vector3d S(0.004, 0.002, 0.05);
  const AnalyticScene scene = MakeScene(testing::MakeSphere(S, 0.05).AsHit(), Eigen::Vector3d(0, 0, 0.05), 160, 120, 200);
  SphereCompressionOptions o = Options(CompressionMode::kFast, 8, 0.5);
  SphereCompression one(scene.hull, scene.sphere.center, scene.sphere.radius, o);
  one.Run();
  o.rays_per_step = 100;
  SphereCompression chunks(scene.hull, scene.sphere.center, scene.sphere.radius, o);
  std::vector<std::size_t> fixed_per_snapshot;
  const auto summary = chunks.Run([&](std::shared_ptr<const SurfaceSnapshot> s) {
    fixed_per_snapshot.push_back(static_cast<std::size_t>(
        std::count(s->states.begin(), s->states.end(), PointState::kFixed)));
  });
  EXPECT_EQ(summary.iterations, (6 * 8 * 8 + 99) / 100);
  ASSERT_GE(fixed_per_snapshot.size(), 3u);
  EXPECT_EQ(fixed_per_snapshot.front(), 0u);
  EXPECT_EQ(fixed_per_snapshot[1], 100u);
  EXPECT_EQ(fixed_per_snapshot.back(), 6u * 8 * 8);
  for (std::size_t i = 0; i < one.Distances().size(); ++i)
    EXPECT_NEAR(one.Distances()[i], chunks.Distances()[i], 1e-12) << "point " << i;
}

TEST(SphereCompression, EmptySilhouetteLosesEveryPointAndEnds) {
  const Eigen::Vector3d S(0, 0, 0.05);
  AnalyticScene scene = MakeScene(testing::MakeSphere(S, 0.05).AsHit(), S, 160, 120, 200);
  std::vector<cv::Mat> masks = scene.masks;
  masks[4].setTo(0);
  auto hull = std::make_shared<VisualHullTest>(scene.cameras, masks);
  for (CompressionMode mode : {CompressionMode::kFast, CompressionMode::kPaper}) {
    SphereCompression sc(hull, scene.sphere.center, scene.sphere.radius, Options(mode, 6, 0.5));
    const auto summary = sc.Run();
    EXPECT_EQ(summary.termination, CompressionTermination::kAllFixedOrLost);
    EXPECT_EQ(summary.points_lost, summary.points_total) << ToString(mode);
  }
}

TEST(SphereCompression, FullSilhouetteCarvesNothingButTheOthersStillDo) {
  const Eigen::Vector3d S(0, 0, 0.05);
  AnalyticScene scene = MakeScene(testing::MakeSphere(S, 0.05).AsHit(), S, 320, 240, 400, 0.5, true);
  std::vector<cv::Mat> masks = scene.masks;
  masks[2].setTo(255);
  VisualHullTestOptions coverage;
  coverage.mask_is_coverage = true;
  auto hull = std::make_shared<VisualHullTest>(scene.cameras, masks, coverage);
  std::vector<bool> use(scene.cameras.size(), true);
  use[2] = false;
  for (CompressionMode mode : {CompressionMode::kFast, CompressionMode::kPaper}) {
    SphereCompression sc(hull, scene.sphere.center, scene.sphere.radius, Options(mode, 8, 0.25));
    const auto summary = sc.Run();
    EXPECT_EQ(summary.points_fixed, summary.points_total) << ToString(mode);
    for (const auto& p : sc.Positions()) EXPECT_LE(std::abs(SphereHullDeviationPx(scene.cameras, S, 0.05, p, use)), 0.5);
  }
}

TEST(SphereCompression, StepsOneIterationAtATimeAndStopsAtMaxIterations) {
  const Eigen::Vector3d S(0, 0, 0.05);
  AnalyticScene scene = MakeScene(testing::MakeSphere(S, 0.05).AsHit(), S, 160, 120, 200);
  SphereCompressionOptions o = Options(CompressionMode::kPaper, 6, 0.5);
  o.max_iterations = 3;
  SphereCompression sc(scene.hull, scene.sphere.center, scene.sphere.radius, o);
  const auto initial = sc.Snapshot();
  EXPECT_EQ(initial->iteration, 0);
  for (const auto& p : initial->positions) EXPECT_NEAR((p - scene.sphere.center).norm(), scene.sphere.radius, 1e-12);
  EXPECT_TRUE(sc.Step());
  EXPECT_EQ(sc.Snapshot()->iteration, 1);
  EXPECT_TRUE(sc.Step());
  EXPECT_FALSE(sc.Step());
  EXPECT_FALSE(sc.Step());
  EXPECT_EQ(sc.Summary().termination, CompressionTermination::kMaxIterations);
  EXPECT_EQ(sc.Summary().iterations, 3);
  EXPECT_TRUE(sc.Snapshot()->final);
}

TEST(SphereCompression, RejectsBadArguments) {
  const Eigen::Vector3d S(0, 0, 0.05);
  AnalyticScene scene = MakeScene(testing::MakeSphere(S, 0.05).AsHit(), S, 80, 60, 100);
  EXPECT_THROW(SphereCompression(scene.hull, S, -1.0), Error);
  EXPECT_THROW(SphereCompression(nullptr, S, 1.0), Error);
  SphereCompressionOptions o;
  o.tolerance_px = 0;
  EXPECT_THROW(SphereCompression(scene.hull, S, 0.1, o), Error);
  EXPECT_EQ(ParseCompressionMode("sphere-paper"), CompressionMode::kPaper);
  EXPECT_THROW(ParseCompressionMode("voxel"), Error);
}

}  // namespace
}  // namespace fvg
