#pragma once
// From a dataset to a ready sphere compression (SPEC stages 2-3 for datasets with masks):
// masks and cameras, the hull test, the centre from the centroid rays and the verified
// bounding sphere. Used by fvg-reconstruct and the end-to-end pipeline.
#include <memory>
#include <string>
#include <vector>

#include "fvg/io/dataset.h"
#include "fvg/recon/center.h"
#include "fvg/recon/sphere_compression.h"
#include "fvg/recon/visual_hull_test.h"

namespace fvg {

struct SphereSetupOptions {
  VisualHullTestOptions hull;
  BoundingSphereOptions sphere;
  bool use_true_poses = false;  // cam_from_world_true where present (synthetic data)
  // Views with a silhouette covering >= this fraction of the image carve nothing; they are
  // kept (documented handling) and reported in `full_views`.
  double full_fraction = 0.99;
};

struct SphereSetup {
  std::vector<Camera> cameras;
  std::vector<cv::Mat> masks;                        // CV_8UC1 0/255 (or coverage)
  std::vector<Eigen::Vector2d> centroids;            // per view, pixels
  std::vector<std::vector<Eigen::Vector2d>> contours;  // outer contour points per view
  std::vector<std::string> full_views;               // names of views with (nearly) full silhouettes
  std::shared_ptr<VisualHullTest> hull;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double center_rms_ray_distance = 0.0;
  BoundingSphere sphere;
  double time_ms = 0.0;  // hull test + centre + sphere (no file reading)
};

// Reads every view's mask (fvg::Error naming the view when one has none: run fvg-silhouettes
// first, or when one is empty) and prepares the reconstruction.
SphereSetup PrepareSphereSetup(const Dataset& dataset, const SphereSetupOptions& options = {});
// Same from masks and cameras already in memory (masks: CV_8UC1, non-zero = object).
SphereSetup PrepareSphereSetup(std::vector<Camera> cameras, std::vector<cv::Mat> masks,
                               const std::vector<std::string>& view_names, const SphereSetupOptions& options = {});

}  // namespace fvg
