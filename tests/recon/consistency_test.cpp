// Silhouette consistency, holes across views, the deepest-point centre and the sphere set-up's
// dataset sphere, on analytic scenes (masks rasterised from the shapes, independent truth).
#include "fvg/recon/silhouette_consistency.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "analytic_scene.h"
#include "fvg/core/error.h"
#include "fvg/recon/center.h"
#include "fvg/recon/dataset_silhouettes.h"
#include "fvg/recon/sphere_setup.h"
#include "scene_fixture.h"

namespace fvg {
namespace {

using testing::AnalyticScene;
using testing::MakeScene;

// Deep copies (cv::Mat copies share their pixels).
std::vector<cv::Mat> Clone(const std::vector<cv::Mat>& in) {
  std::vector<cv::Mat> out;
  for (const cv::Mat& m : in) out.push_back(m.clone());
  return out;
}

testing::Ellipsoid TestEllipsoid() {
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 0.5).normalized()).toRotationMatrix();
  return testing::Ellipsoid(Eigen::Vector3d(0, 0.005, 0.045), rot * Eigen::Vector3d(0.06, 0.04, 0.03).asDiagonal());
}

double Radius(const cv::Mat& mask) { return std::sqrt(cv::countNonZero(mask) / M_PI); }

TEST(Consistency, CleanViewsAreNotSuspect) {
  for (const testing::RayHit& hit : {TestEllipsoid().AsHit(), testing::Torus{Eigen::Vector3d(0, 0, 0.05), 0.04, 0.015}.AsHit()}) {
    const AnalyticScene scene = MakeScene(hit, Eigen::Vector3d(0, 0, 0.05), 200, 150, 250);
    const SilhouetteConsistency c =
        CheckSilhouetteConsistency(scene.cameras, scene.masks, {}, scene.sphere.center, scene.sphere.radius);
    EXPECT_TRUE(c.suspects.empty()) << c.message;
    ASSERT_EQ(c.views.size(), scene.cameras.size());
    for (const ViewConsistency& v : c.views) {
      EXPECT_GT(v.covered_fraction, 0.99) << v.name;  // the others' hull holds every mask
      EXPECT_LT(v.carved_fraction, 0.01) << v.name;
    }
  }
}

TEST(Consistency, TheViewThatCarvesAwayWhatOthersKeepIsNamedAndRepaired) {
  const AnalyticScene scene = MakeScene(TestEllipsoid().AsHit(), Eigen::Vector3d(0, 0, 0.05));
  const std::size_t bad = 5;
  std::vector<cv::Mat> masks = Clone(scene.masks);
  // A missing part: a disc of 40 % of the silhouette's radius cut out at its edge.
  const cv::Moments m = cv::moments(masks[bad], true);
  const cv::Point2d centroid(m.m10 / m.m00, m.m01 / m.m00);
  const double r = Radius(masks[bad]);
  cv::Mat erased(masks[bad].size(), CV_8UC1, cv::Scalar(0));
  cv::circle(erased, cv::Point(static_cast<int>(centroid.x + 0.8 * r), static_cast<int>(centroid.y)),
             static_cast<int>(0.4 * r), cv::Scalar(255), cv::FILLED);
  erased &= masks[bad];
  masks[bad].setTo(0, erased);
  std::vector<std::string> names;
  for (std::size_t v = 0; v < masks.size(); ++v) names.push_back("v" + std::to_string(v));
  const SilhouetteConsistency c =
      CheckSilhouetteConsistency(scene.cameras, masks, names, scene.sphere.center, scene.sphere.radius);
  ASSERT_EQ(c.suspects, std::vector<std::size_t>{bad}) << c.message;
  EXPECT_NE(c.views[bad].reason.find("misses"), std::string::npos);
  EXPECT_GT(c.views[bad].missed_fraction, c.views[0].missed_fraction);
  // The carved region is where the cut is.
  EXPECT_LT(std::hypot(c.views[bad].carved_centroid.x() - (centroid.x + 0.8 * r), c.views[bad].carved_centroid.y() - centroid.y),
            0.4 * r);
  // Repair: most of the cut comes back, from the others' hull (which is larger than the object
  // there, as a hull is), and nothing far from the cut is added.
  const cv::Mat repaired = RepairedMask(c, bad, masks[bad]);
  const double restored = cv::countNonZero(repaired & erased) / static_cast<double>(cv::countNonZero(erased));
  EXPECT_GT(restored, 0.7);
  EXPECT_EQ(cv::countNonZero(repaired & ~(masks[bad] | c.others_hull[bad])), 0);
  cv::Mat near_cut(masks[bad].size(), CV_8UC1, cv::Scalar(0));
  cv::circle(near_cut, cv::Point(static_cast<int>(centroid.x + 0.8 * r), static_cast<int>(centroid.y)),
             static_cast<int>(0.8 * r), cv::Scalar(255), cv::FILLED);
  EXPECT_EQ(cv::countNonZero(repaired & ~masks[bad] & ~near_cut), 0);
  EXPECT_EQ(RepairedMask(c, 0, masks[0]).data, masks[0].data);  // not suspect: as it is
  // Drop leaves the others.
  std::vector<Camera> cameras = scene.cameras;
  std::vector<cv::Mat> kept = masks;
  std::vector<std::string> kept_names = names;
  EXPECT_EQ(ApplySuspectAction(c, SuspectAction::kDrop, &cameras, &kept, &kept_names), std::vector<std::size_t>{bad});
  EXPECT_EQ(cameras.size(), scene.cameras.size() - 1);
  EXPECT_EQ(std::find(kept_names.begin(), kept_names.end(), "v5"), kept_names.end());
  EXPECT_EQ(SuspectLines(c).size(), 1u);
}

TEST(Consistency, HolesStayWhereAnotherViewSeesThroughThem) {
  // The torus: its hole is seen by the top view and the first ring. A fake hole (a dark patch)
  // punched into one view of it is filled; the real ones stay.
  const testing::Torus torus{Eigen::Vector3d(0, 0, 0.05), 0.04, 0.015};
  const AnalyticScene scene = MakeScene(torus.AsHit(), Eigen::Vector3d(0, 0, 0.05), 200, 150, 250);
  std::vector<cv::Mat> masks = Clone(scene.masks);
  std::vector<int> real(masks.size());
  for (std::size_t v = 0; v < masks.size(); ++v) {
    cv::Mat labels;
    std::vector<int> areas;
    real[v] = LabelHoles(masks[v], &labels, &areas);
  }
  ASSERT_GE(real[0], 1);  // the top view sees through
  const std::size_t patched = 9;  // a ring-2 view (80 degrees): no hole of its own
  ASSERT_EQ(real[patched], 0);
  const cv::Moments m = cv::moments(masks[patched], true);
  cv::circle(masks[patched], cv::Point(static_cast<int>(m.m10 / m.m00), static_cast<int>(m.m01 / m.m00)), 6,
             cv::Scalar(0), cv::FILLED);
  const HoleResolution h = ResolveHoles(scene.cameras, masks, scene.sphere.center, scene.sphere.radius);
  EXPECT_EQ(h.holes_filled[patched], 1);
  EXPECT_EQ(h.holes_kept[patched], 0);
  for (std::size_t v = 0; v < masks.size(); ++v) {
    if (v == patched) continue;
    EXPECT_EQ(h.holes_kept[v], real[v]) << "view " << v;
    EXPECT_EQ(h.holes_filled[v], 0) << "view " << v;
  }
  EXPECT_EQ(cv::countNonZero(h.masks[patched] != scene.masks[patched]), 0);  // the patch is gone
  // Only examined views are changed.
  std::vector<std::uint8_t> examine(masks.size(), 0);
  const HoleResolution none = ResolveHoles(scene.cameras, masks, scene.sphere.center, scene.sphere.radius, {}, {}, 1, examine);
  EXPECT_EQ(none.holes_filled[patched], 0);
}

// The names fvg-silhouettes, fvg-reconstruct and fvg-run read (--holes, --suspect-views) and
// show as defaults come from the enums and parse back to them.
TEST(Consistency, HoleModeAndSuspectActionNamesParseBack) {
  EXPECT_EQ(ToString(HoleMode::kAcrossViews), "across-views");
  EXPECT_EQ(ToString(HoleMode::kKeep), "keep");
  for (HoleMode mode : {HoleMode::kAcrossViews, HoleMode::kKeep}) EXPECT_EQ(ParseHoleMode(ToString(mode)), mode);
  EXPECT_THROW(ParseHoleMode("fill"), Error);
  EXPECT_EQ(ToString(DatasetSilhouetteOptions{}.holes), "across-views");
  for (SuspectAction action : {SuspectAction::kKeep, SuspectAction::kDrop, SuspectAction::kRepair})
    EXPECT_EQ(ParseSuspectAction(ToString(action)), action);
  EXPECT_EQ(ToString(DatasetSilhouetteOptions{}.suspects), "keep");
}

TEST(DeepestPoint, InsideTheHullAndAtItsMiddle) {
  const testing::Ellipsoid e = TestEllipsoid();
  const AnalyticScene scene = MakeScene(e.AsHit(), Eigen::Vector3d(0, 0, 0.05));
  const Eigen::Vector3d r = Eigen::Vector3d::Constant(scene.sphere.radius);
  const DeepestPoint d = FindDeepestPoint(*scene.hull, scene.sphere.center - r, scene.sphere.center + r);
  ASSERT_TRUE(d.found) << d.message;
  EXPECT_TRUE(scene.hull->Contains(d.point));
  // An ellipsoid's hull is about the ellipsoid: the deepest point is near its centre, about a
  // smallest semi-axis from the outline.
  EXPECT_LT((d.point - e.center).norm(), 0.1 * 0.03) << d.point.transpose();
  EXPECT_NEAR(d.depth_m, 0.03, 0.006);
  EXPECT_NEAR(HullInsideDistance(*scene.hull, d.point), d.depth_m, 1e-12);
  EXPECT_LT(HullInsideDistance(*scene.hull, scene.sphere.center + 0.99 * r), 0);
  // The torus (centroid rays meet in its hole): the deepest point is in the tube.
  const testing::Torus torus{Eigen::Vector3d(0, 0, 0.05), 0.04, 0.015};
  const AnalyticScene ring = MakeScene(torus.AsHit(), Eigen::Vector3d(0, 0, 0.05), 200, 150, 250);
  EXPECT_FALSE(ring.hull->Contains(ring.center));  // the paper's centre is outside the hull
  const Eigen::Vector3d rr = Eigen::Vector3d::Constant(ring.sphere.radius);
  const DeepestPoint t = FindDeepestPoint(*ring.hull, ring.sphere.center - rr, ring.sphere.center + rr);
  ASSERT_TRUE(t.found);
  EXPECT_LT(torus.DistanceToCore(t.point), 0.5 * torus.r) << t.point.transpose();
}

TEST(SphereSetup, DeepestCentreByDefaultAndTheDatasetSphereWhenTheViewsBoundNone) {
  const testing::Torus torus{Eigen::Vector3d(0, 0, 0.05), 0.04, 0.015};
  const AnalyticScene ring = MakeScene(torus.AsHit(), Eigen::Vector3d(0, 0, 0.05), 200, 150, 250);
  std::vector<std::string> names(ring.cameras.size(), "v");
  for (std::size_t v = 0; v < names.size(); ++v) names[v] += std::to_string(v);
  const SphereSetup deepest = PrepareSphereSetup(ring.cameras, ring.masks, names);
  EXPECT_EQ(deepest.center_method, "deepest point");
  EXPECT_GT(deepest.center_inside_distance, 0);
  EXPECT_TRUE(deepest.hull->Contains(deepest.center));
  SphereSetupOptions ls;
  ls.center = CenterChoice::kCentroidRays;
  const SphereSetup paper = PrepareSphereSetup(ring.cameras, ring.masks, names, ls);
  // The sphere is centred on the deepest point and verified there: no point of it inside the hull.
  EXPECT_EQ(deepest.sphere.center, deepest.center);
  EXPECT_EQ(CountSpherePointsInsideHull(*deepest.hull, deepest.center, deepest.sphere.radius, 24), 0);
  EXPECT_EQ(deepest.sphere.message.find("enlarged"), std::string::npos) << deepest.sphere.message;
  EXPECT_EQ(paper.center_method, "centroid rays");
  EXPECT_LT(paper.center_inside_distance, 0);  // in the hole
  EXPECT_EQ(ParseCenterChoice("ls"), CenterChoice::kCentroidRays);
  EXPECT_THROW(ParseCenterChoice("middle"), Error);

  // Views that all see the object cut by their frame bound no sphere; the error says what to
  // give, and a known sphere is used instead.
  std::vector<Camera> close = ring.cameras;
  for (Camera& c : close) c.intrinsics.fx = c.intrinsics.fy = 1000;  // zoomed in: the torus fills the frame
  std::vector<cv::Mat> masks;
  for (const Camera& c : close) masks.push_back(testing::RasteriseMask(c, torus.AsHit()));
  try {
    PrepareSphereSetup(close, masks, names);
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("silhouettes touch the image border"), std::string::npos) << what;
    EXPECT_NE(what.find("source.unit_sphere_world"), std::string::npos) << what;
  }
  SphereSetupOptions known;
  known.known_sphere = KnownSphere{Eigen::Vector3d(0, 0, 0.05), 0.08, "test"};
  const SphereSetup s = PrepareSphereSetup(close, masks, names, known);
  EXPECT_EQ(s.sphere_source, "test");
  EXPECT_GT(s.center_inside_distance, 0);
  EXPECT_NEAR(s.sphere.radius, 0.08 + (s.center - Eigen::Vector3d(0, 0, 0.05)).norm(), 1e-12);
  // The known sphere holds the object: it bounds the hull test (outside it is outside, whatever
  // the views say), and it is the region the exact hull and voxel carving cut.
  EXPECT_TRUE(s.region_bounds_hull);
  EXPECT_EQ(s.region.center, Eigen::Vector3d(0, 0, 0.05));
  EXPECT_EQ(s.region.radius, 0.08);
  ASSERT_TRUE(s.hull->options().bounding_ball.has_value());
  EXPECT_EQ(s.hull->options().bounding_ball->radius, 0.08);
  EXPECT_NE(s.sphere.message.find("outside the dataset's sphere"), std::string::npos) << s.sphere.message;
  // On the torus's core circle (inside the object) but the ball moved off it: outside.
  const Eigen::Vector3d on_core(0.04, 0, 0.05);
  EXPECT_TRUE(s.hull->Contains(on_core));
  s.hull->SetBoundingBall(VisualHullTestOptions::Ball{Eigen::Vector3d(-0.05, 0, 0.05), 0.06});
  EXPECT_FALSE(s.hull->Contains(on_core));
  EXPECT_THROW(s.hull->SetBoundingBall(VisualHullTestOptions::Ball{Eigen::Vector3d::Zero(), -1.0}), Error);
  // A sphere verified around the centre needs no ball.
  EXPECT_FALSE(deepest.region_bounds_hull);
  EXPECT_FALSE(deepest.hull->options().bounding_ball.has_value());
  EXPECT_EQ(deepest.region.radius, deepest.sphere.radius);
}

TEST(SphereSetup, TheTableTheDatasetStatesBoundsTheHull) {
  Dataset d;
  d.root = "/nowhere";
  EXPECT_FALSE(DatasetSupportPlane(d).has_value());  // a real photo set states none
  EXPECT_FALSE(ChooseSupportPlane(TablePlaneChoice::kAuto, d).has_value());
  EXPECT_EQ(*ChooseSupportPlane(TablePlaneChoice::kOn, d), Eigen::Vector4d(0, 0, 1, 0));  // on: z = 0
  d.extra["scene"] = {{"table", {{"plane_z", 0.02}, {"visible", false}}}};                // fvg-render's key
  EXPECT_EQ(*DatasetSupportPlane(d), Eigen::Vector4d(0, 0, 1, -0.02));
  EXPECT_EQ(*ChooseSupportPlane(TablePlaneChoice::kAuto, d), Eigen::Vector4d(0, 0, 1, -0.02));
  EXPECT_EQ(*ChooseSupportPlane(TablePlaneChoice::kOn, d), Eigen::Vector4d(0, 0, 1, -0.02));
  EXPECT_FALSE(ChooseSupportPlane(TablePlaneChoice::kOff, d).has_value());
  EXPECT_EQ(ParseTablePlaneChoice("off"), TablePlaneChoice::kOff);
  EXPECT_EQ(ToString(TablePlaneChoice::kAuto), "auto");
  EXPECT_THROW(ParseTablePlaneChoice("maybe"), Error);
  // The cube of the exact hull stops at a horizontal table; other planes leave it.
  EXPECT_EQ(RaiseToSupportPlane(Eigen::Vector3d(-1, -1, -1), *DatasetSupportPlane(d)), Eigen::Vector3d(-1, -1, 0.02));
  EXPECT_EQ(RaiseToSupportPlane(Eigen::Vector3d(-1, -1, 0.5), *DatasetSupportPlane(d)), Eigen::Vector3d(-1, -1, 0.5));
  EXPECT_EQ(RaiseToSupportPlane(Eigen::Vector3d(-1, -1, -1), Eigen::Vector4d(1, 0, 0, 0)), Eigen::Vector3d(-1, -1, -1));
  d.extra["scene"] = {{"table", {{"plane_z", "low"}}}};
  try {
    DatasetSupportPlane(d);
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("scene.table needs a number 'plane_z'"), std::string::npos) << e.what();
  }
}

TEST(SphereSetup, DatasetSphereFromTheImportersKeys) {
  Dataset d;
  d.root = "/nowhere";
  EXPECT_FALSE(DatasetSphere(d).has_value());
  d.extra["source"] = {{"unit_sphere_world", {{"center", {0.1, 0.2, 0.3}}, {"radius", 0.5}}}};
  auto s = DatasetSphere(d);
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->center, Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_EQ(s->radius, 0.5);
  d.extra["source"] = {{"bounding_box", {{"min", {-1, -2, -3}}, {"max", {1, 2, 3}}}}};
  s = DatasetSphere(d);
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->center, Eigen::Vector3d::Zero());
  EXPECT_NEAR(s->radius, std::sqrt(14.0), 1e-12);
  d.extra["source"] = {{"unit_sphere_world", {{"center", {0.1, 0.2}}, {"radius", 0.5}}}};
  EXPECT_THROW(DatasetSphere(d), Error);
}

}  // namespace
}  // namespace fvg
