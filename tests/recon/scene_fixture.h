#pragma once
// A reconstruction scene from an analytic shape: paper stations, exact masks, hull test,
// centre from centroid rays and the verified bounding sphere.
#include <memory>
#include <opencv2/imgproc.hpp>

#include "analytic_scene.h"
#include "fvg/recon/center.h"
#include "fvg/recon/visual_hull_test.h"

namespace fvg::testing {

struct AnalyticScene {
  std::vector<Camera> cameras;
  std::vector<cv::Mat> masks;
  std::shared_ptr<VisualHullTest> hull;
  Eigen::Vector3d center;
  BoundingSphere sphere;
};

inline Eigen::Vector2d MaskCentroid(const cv::Mat& mask) {
  const cv::Moments m = cv::moments(mask, true);
  return {m.m10 / m.m00, m.m01 / m.m00};
}

inline std::vector<Eigen::Vector2d> MaskContour(const cv::Mat& mask) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  std::vector<Eigen::Vector2d> out;
  for (const auto& c : contours)
    for (const auto& p : c) out.emplace_back(p.x, p.y);
  return out;
}

inline AnalyticScene MakeScene(const RayHit& hit, const Eigen::Vector3d& target, int width = 320, int height = 240,
                               double focal = 400, double distance = 0.5,
                               bool coverage = false) {
  AnalyticScene s;
  s.cameras = PaperStations(target, distance, width, height, focal);
  for (const Camera& c : s.cameras) s.masks.push_back(coverage ? RasteriseCoverage(c, hit) : RasteriseMask(c, hit));
  VisualHullTestOptions hull_options;
  hull_options.mask_is_coverage = coverage;
  s.hull = std::make_shared<VisualHullTest>(s.cameras, s.masks, hull_options);
  std::vector<Eigen::Vector2d> centroids;
  std::vector<std::vector<Eigen::Vector2d>> contours;
  for (const cv::Mat& m : s.masks) {
    const cv::Mat binary = m >= 128;
    centroids.push_back(MaskCentroid(binary));
    contours.push_back(MaskContour(binary));
  }
  s.center = TriangulateCentroidRays(s.cameras, centroids);
  s.sphere = EstimateBoundingSphere(*s.hull, s.center, contours);
  return s;
}

}  // namespace fvg::testing
