#pragma once
// Ray-casting renderer (CGAL AABB tree over the object's triangles, in one .cpp behind a pimpl).
// One ray per pixel centre: pixel (u, v) -> CameraIntrinsics::NormalizedFromImage -> world ray,
// so masks are exact (no antialiasing) and distortion is honoured. Rows are rendered in
// parallel with TBB.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <opencv2/core.hpp>

#include "fvg/core/camera.h"
#include "fvg/sim/scene.h"

namespace fvg {

struct RenderOptions {
  bool with_depth = false;     // fill RenderedView::depth
  double noise_sigma = 0.0;    // Gaussian image noise, standard deviation in grey levels (0-255)
  std::uint64_t noise_seed = 0;
  int threads = 0;             // 0: all cores (TBB default), 1: single thread, n: at most n
  // Image antialiasing: the colour is the mean of supersampling^2 stratified sub-pixel rays
  // (mask and depth stay those of the pixel-centre ray). 1 = one ray per pixel.
  int supersampling = 1;

  bool Check(std::string* why = nullptr) const;
};

struct RenderedView {
  cv::Mat image;  // CV_8UC3, BGR
  cv::Mat mask;   // CV_8UC1, 255 where the pixel-centre ray hits the object first, else 0
  cv::Mat depth;  // CV_32FC1 camera z (m) of the first surface hit (object or table), 0 for
                  // background; empty unless RenderOptions::with_depth
  std::size_t rays_cast = 0;
  std::size_t object_pixels = 0;
  double time_ms = 0.0;
};

struct RayHit {
  double distance = 0.0;          // along the (unit) ray direction
  Eigen::Vector3d point;          // world
  Eigen::Vector3d normal;         // unit, shading normal facing the ray origin
  int face = -1;                  // object face index
};

class Renderer {
 public:
  // Builds the AABB tree once (a 16k-triangle mesh takes a few ms). Throws on a bad scene.
  explicit Renderer(Scene scene);
  ~Renderer();
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;

  RenderedView RenderView(const Camera& camera, const RenderOptions& options = {}) const;

  // First hit of a world ray with the object (thread-safe).
  std::optional<RayHit> CastObject(const Ray& ray) const;

  const Scene& scene() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fvg
