// Real photographs: the Middlebury dino (16 views, black background). Cameras are parsed here
// directly from dinoSR_par.txt (P = K [R | t]), independently of fvg_import.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <iostream>
#include <opencv2/imgproc.hpp>

#include "fvg/io/dataset.h"
#include "fvg/io/image_io.h"
#include "fvg/recon/dataset_silhouettes.h"
#include "fvg/recon/multi_center.h"
#include "fvg/recon/silhouette_consistency.h"
#include "fvg/recon/sphere_compression.h"
#include "fvg/recon/sphere_setup.h"
#include "fvg/silhouette/silhouette.h"
#include "fvg_test.h"

namespace fvg {
namespace {

// The dino as a dataset in memory (images read from the shared folder, no masks).
Dataset DinoDataset() {
  const auto dir = testing::SharedDatasets() / "images/middlebury_dinoSparseRing";
  std::ifstream in(dir / "dinoSR_par.txt");
  int n = 0;
  in >> n;
  EXPECT_EQ(n, 16);
  Dataset d;
  d.root = dir;
  for (int i = 0; i < n; ++i) {
    DatasetView v;
    Eigen::Matrix3d K, R;
    Eigen::Vector3d t;
    in >> v.image;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) in >> K(r, c);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) in >> R(r, c);
    in >> t.x() >> t.y() >> t.z();
    EXPECT_TRUE(in.good());
    v.name = v.image.substr(0, v.image.size() - 4);
    v.camera.width = 640;
    v.camera.height = 480;
    v.camera.fx = K(0, 0);
    v.camera.fy = K(1, 1);
    v.camera.cx = K(0, 2);
    v.camera.cy = K(1, 2);
    // The published R is orthonormal to ~1e-6 only: its nearest rotation.
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
    v.cam_from_world = Rigid3d(Eigen::Matrix3d(svd.matrixU() * svd.matrixV().transpose()), t);
    d.views.push_back(v);
  }
  return d;
}

// The dataset README's recipe: grey > 0.19 * 255, dilate 10, erode 7.
SilhouetteOptions Recipe() { return SilhouetteOptions::Classic(ThresholdMode::kFixed, 0.19 * 255, 10, 7); }

// Every fixed point lies in the hull or within the tolerance of it, and on its boundary: on
// the outline of at least one view or where a view's image ends (the dino leaves the frame in
// some views, and a view does not veto beyond its image).
void ExpectOnTheHullBoundary(const VisualHullTest& hull, const std::vector<Eigen::Vector3d>& points,
                             const Eigen::Vector3d& center, double radius, const std::string& what) {
  for (const auto& p : points) {
    // Where few views see, the hull reaches through the verified sphere (a view does not veto
    // beyond its image; the sphere is verified on a finite grid): points fixed within a coarse
    // step of the sphere where the hull goes on beyond it.
    const Eigen::Vector3d u = (p - center).normalized();
    if ((p - center).norm() > 0.94 * radius && hull.Contains(center + 1.01 * radius * u)) continue;
    double worst = -1e9, best = 1e9;
    for (std::size_t v = 0; v < hull.NumViews(); ++v) {
      double phi = 0;
      const ViewTest t = hull.TestView(v, p, &phi);
      const auto px = hull.camera(v).ProjectWorld(p);
      if (px) {
        const auto& k = hull.camera(v).intrinsics;
        const double edge = std::min({px->x() + 0.5, k.width - 0.5 - px->x(), px->y() + 0.5, k.height - 0.5 - px->y()});
        best = std::min(best, std::abs(edge));
      }
      if (t == ViewTest::kOutsideImage) continue;
      worst = std::max(worst, phi);
      best = std::min(best, std::abs(phi));
    }
    EXPECT_LT(worst, 1.5) << what;
    EXPECT_LT(best, 2.5) << what;
  }
}

TEST(Middlebury, DinoReconstructsWithBothMethods) {
  FVG_REQUIRE_SHARED("images/middlebury_dinoSparseRing/dinoSR_par.txt");
  const Dataset d = DinoDataset();
  std::vector<cv::Mat> masks;
  std::vector<std::string> names;
  for (std::size_t i = 0; i < d.views.size(); ++i) {
    masks.push_back(ExtractSilhouette(ReadImage(d.ImagePath(i)), Recipe()).mask);
    names.push_back(d.views[i].name);
  }
  for (CenterChoice choice : {CenterChoice::kDeepest, CenterChoice::kCentroidRays}) {
    SphereSetupOptions so;
    so.center = choice;
    const SphereSetup setup = PrepareSphereSetup(d.GivenCameras(), masks, names, so);
    // Upstream tight bounding box of the dinosaur: the centre lies inside it; the sphere is at
    // least as wide as the box's longest side and not absurdly larger than its diagonal.
    const Eigen::Vector3d lo(-0.061897, -0.018874, -0.057845), hi(0.010897, 0.068227, 0.015495);
    EXPECT_TRUE((setup.center.array() > lo.array()).all() && (setup.center.array() < hi.array()).all())
        << setup.center.transpose();
    EXPECT_GT(2 * setup.sphere.radius, (hi - lo).maxCoeff());
    EXPECT_LT(setup.sphere.radius, (hi - lo).norm());
    if (choice == CenterChoice::kDeepest) {
      EXPECT_TRUE(setup.hull->Contains(setup.center));
      EXPECT_GT(setup.center_inside_distance, 0.005);  // metres from the outline in every view
    }
    for (CompressionMode mode : {CompressionMode::kFast, CompressionMode::kPaper}) {
      SphereCompressionOptions o;
      o.mode = mode;
      o.grid_resolution = 12;
      SphereCompression sc(setup.hull, setup.center, setup.sphere.radius, o);
      const auto summary = sc.Run();
      EXPECT_EQ(summary.termination, CompressionTermination::kAllFixedOrLost) << ToString(mode);
      EXPECT_EQ(summary.points_lost, 0u) << ToString(mode);
      ExpectOnTheHullBoundary(*setup.hull, sc.Positions(), setup.center, setup.sphere.radius,
                              ToString(mode) + ", " + ToString(choice));
    }
  }
}

// The acceptance on the bundled dino with default flags: every view's mask close to the
// recipe's, the hull of the default masks within a pixel of the recipe's, few points lost.
TEST(Middlebury, DinoDefaultsMatchTheRecipeAndLoseFewPoints) {
  FVG_REQUIRE_SHARED("images/middlebury_dinoSparseRing/dinoSR_par.txt");
  const Dataset d = DinoDataset();
  const DatasetSilhouettes defaults = ComputeDatasetSilhouettes(d, DatasetSilhouetteOptions{});
  ASSERT_TRUE(defaults.consistency.has_value());
  EXPECT_TRUE(defaults.consistency->suspects.empty()) << defaults.consistency->message;
  std::vector<cv::Mat> default_masks, recipe_masks;
  std::vector<std::string> names;
  double worst_iou = 1, worst_iou_filled = 1;
  for (std::size_t i = 0; i < d.views.size(); ++i) {
    const cv::Mat recipe = ExtractSilhouette(ReadImage(d.ImagePath(i)), Recipe()).mask;
    cv::Mat labels;
    std::vector<int> areas;
    LabelHoles(recipe, &labels, &areas);
    const cv::Mat filled = recipe | (labels > 0);
    const cv::Mat& mask = defaults.silhouettes[i].mask;
    const double iou = cv::countNonZero(mask & recipe) / static_cast<double>(cv::countNonZero(mask | recipe));
    const double iou_filled = cv::countNonZero(mask & filled) / static_cast<double>(cv::countNonZero(mask | filled));
    std::cout << d.views[i].name << ": IoU with the recipe " << iou << ", with the recipe's holes filled "
              << iou_filled << "\n";
    worst_iou = std::min(worst_iou, iou);
    worst_iou_filled = std::min(worst_iou_filled, iou_filled);
    // The recipe's holes are shading inside the object (no other view sees through them);
    // apart from them the masks agree.
    EXPECT_GE(iou_filled, 0.98) << d.views[i].name;
    default_masks.push_back(mask);
    recipe_masks.push_back(recipe);
    names.push_back(d.views[i].name);
  }
  RecordProperty("worst_iou_with_recipe", std::to_string(worst_iou));
  RecordProperty("worst_iou_with_recipe_holes_filled", std::to_string(worst_iou_filled));

  const SphereSetup setup = PrepareSphereSetup(d.GivenCameras(), default_masks, names);

  // A view that misses part of the object is named and repaired: a disc of 45 px cut out of
  // dinoSR0005's mask where the body meets the frame's left side (hand-picked on the photo).
  {
    const std::size_t bad = 4;
    std::vector<cv::Mat> cut = default_masks;
    cut[bad] = default_masks[bad].clone();
    cv::Mat disc(cut[bad].size(), CV_8UC1, cv::Scalar(0)), near_disc = disc.clone();
    cv::circle(disc, cv::Point(160, 200), 45, cv::Scalar(255), cv::FILLED);
    cv::circle(near_disc, cv::Point(160, 200), 70, cv::Scalar(255), cv::FILLED);
    const cv::Mat erased = disc & default_masks[bad];
    cut[bad].setTo(0, erased);
    const SilhouetteConsistency c =
        CheckSilhouetteConsistency(d.GivenCameras(), cut, names, setup.sphere.center, setup.sphere.radius);
    ASSERT_EQ(c.suspects, std::vector<std::size_t>{bad}) << c.message;
    const cv::Mat repaired = RepairedMask(c, bad, cut[bad]);
    const double restored = cv::countNonZero(repaired & erased) / static_cast<double>(cv::countNonZero(erased));
    const double added_elsewhere = cv::countNonZero(repaired & ~default_masks[bad] & ~near_disc);
    std::cout << "repair of dinoSR0005: " << restored << " of the cut restored, " << added_elsewhere
              << " px added away from it\n";
    // The repair works at the consistency carve's resolution (1.5 mm voxels, ~6 px discs here):
    // a band of about one voxel footprint along the cut's edge stays missing (0.76 restored).
    EXPECT_GT(restored, 0.7);
    // Concavities only this view sees (the gaps between the back plates) stay carved.
    EXPECT_LT(added_elsewhere, 0.002 * cv::countNonZero(default_masks[bad]));
  }
  const VisualHullTest recipe_hull(d.GivenCameras(), recipe_masks);
  SphereCompressionOptions o;
  o.grid_resolution = 24;
  MultiCenterSummary summary;
  const auto surface = CompressSphereCovered(setup.hull, setup.center, setup.sphere.radius, o, {}, &summary);
  std::cout << summary.message << "\n";
  EXPECT_LE(summary.lost_fraction, 0.05) << summary.message;
  // Distance of each surface point from the recipe's hull, in pixels: the largest over the
  // views that see it of the recipe masks' signed distance at its projection; against the
  // recipe's masks as they are and with their holes (shading) filled. Only points on a
  // silhouette outline of the default hull count: where few views see, both hulls end at the
  // image frames or the sphere, not at an outline.
  std::vector<cv::Mat> filled_masks;
  for (const cv::Mat& m : recipe_masks) {
    cv::Mat labels;
    std::vector<int> areas;
    LabelHoles(m, &labels, &areas);
    filled_masks.push_back(m | (labels > 0));
  }
  const VisualHullTest filled_hull(d.GivenCameras(), filled_masks);
  for (const VisualHullTest* hull : {&recipe_hull, &filled_hull}) {
    std::vector<double> deviation;
    for (std::size_t i = 0; i < surface->positions.size(); ++i) {
      if (surface->states[i] != PointState::kFixed) continue;
      double nearest_outline = 1e9;
      for (std::size_t v = 0; v < setup.hull->NumViews(); ++v) {
        double phi = 0;
        if (setup.hull->TestView(v, surface->positions[i], &phi) != ViewTest::kOutsideImage)
          nearest_outline = std::min(nearest_outline, std::abs(phi));
      }
      if (nearest_outline > 2.5) continue;
      double worst = -1e9;
      for (std::size_t v = 0; v < hull->NumViews(); ++v) {
        double phi = 0;
        if (hull->TestView(v, surface->positions[i], &phi) == ViewTest::kOutsideImage) continue;
        worst = std::max(worst, phi);
      }
      deviation.push_back(std::abs(worst));
    }
    std::sort(deviation.begin(), deviation.end());
    const double median = deviation[deviation.size() / 2], p90 = deviation[deviation.size() * 90 / 100];
    const std::string which = hull == &recipe_hull ? "recipe" : "recipe_holes_filled";
    std::cout << "surface points from the " << which << " hull: median " << median << " px, p90 " << p90
              << " px, max " << deviation.back() << " px\n";
    RecordProperty("hull_deviation_median_px_" + which, std::to_string(median));
    RecordProperty("hull_deviation_p90_px_" + which, std::to_string(p90));
    EXPECT_LE(median, 0.75) << which;
    if (hull == &filled_hull) {
      EXPECT_LE(p90, 1.25) << which;
    }
  }
}

}  // namespace
}  // namespace fvg
