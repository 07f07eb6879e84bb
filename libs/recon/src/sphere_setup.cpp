#include "fvg/recon/sphere_setup.h"

#include "fvg/core/error.h"
#include "fvg/core/progress.h"
#include "fvg/io/image_io.h"
#include "fvg/silhouette/silhouette.h"

namespace fvg {

SphereSetup PrepareSphereSetup(std::vector<Camera> cameras, std::vector<cv::Mat> masks,
                               const std::vector<std::string>& names, const SphereSetupOptions& options) {
  Require(cameras.size() == masks.size() && names.size() == masks.size(), "sphere setup: inconsistent view counts");
  Require(cameras.size() >= 2, "sphere setup: at least two views are needed (got " + std::to_string(cameras.size()) + ")");
  SphereSetup s;
  for (std::size_t i = 0; i < masks.size(); ++i) {
    const cv::Mat binary = options.hull.mask_is_coverage ? cv::Mat(masks[i] >= 128) : cv::Mat(masks[i] > 0);
    const Silhouette sil = AnalyzeMask(binary, SilhouetteOptions::NoCleaning());
    Require(!sil.empty(), "view '" + names[i] + "': empty silhouette (no object pixel in its mask)");
    if (sil.area_px >= options.full_fraction * binary.total()) s.full_views.push_back(names[i]);
    s.centroids.push_back(sil.centroid);
    std::vector<Eigen::Vector2d> outer;
    for (const Contour& c : sil.contours)
      if (!c.is_hole) outer.insert(outer.end(), c.points.begin(), c.points.end());
    s.contours.push_back(std::move(outer));
  }
  Stopwatch watch;
  s.cameras = std::move(cameras);
  s.masks = std::move(masks);
  s.hull = std::make_shared<VisualHullTest>(s.cameras, s.masks, options.hull);
  s.center = TriangulateCentroidRays(s.cameras, s.centroids, &s.center_rms_ray_distance);
  s.sphere = EstimateBoundingSphere(*s.hull, s.center, s.contours, options.sphere);
  s.time_ms = watch.ElapsedMs();
  return s;
}

SphereSetup PrepareSphereSetup(const Dataset& dataset, const SphereSetupOptions& options) {
  std::vector<cv::Mat> masks;
  std::vector<std::string> names;
  for (std::size_t i = 0; i < dataset.views.size(); ++i) {
    const DatasetView& v = dataset.views[i];
    Require(dataset.HasMask(i), (dataset.root / "dataset.json").string() + ": view '" + v.name +
                                    "' has no mask (run fvg-silhouettes on the dataset first)");
    masks.push_back(ReadViewMask(dataset, i));
    names.push_back(v.name);
  }
  return PrepareSphereSetup(options.use_true_poses ? dataset.TrueCameras() : dataset.GivenCameras(),
                            std::move(masks), names, options);
}

}  // namespace fvg
