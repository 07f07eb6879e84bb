// Renderer against closed-form truth: the analytic projection (a conic) of a sphere, depths of
// the table plane and the sphere's top, noise statistics, thread independence.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>

#include "fvg/sim/objects.h"
#include "fvg/sim/render_dataset.h"
#include "fvg/sim/renderer.h"
#include "fvg/sim/stations.h"

namespace fvg {
namespace {

// Rasterises the sphere's image independently: a pixel centre (u, v) sees the sphere iff its
// ray d = K^-1 (u, v, 1) satisfies d^T (X X^T - (|X|^2 - r^2) I) d >= 0 with d.X > 0 (the
// viewing cone tangent to the sphere; its section with the image plane is an ellipse).
cv::Mat AnalyticSphereMask(const CameraIntrinsics& k, const Rigid3d& cam_from_world,
                           const Eigen::Vector3d& center_world, double radius) {
  const Eigen::Vector3d x = cam_from_world * center_world;
  const Eigen::Matrix3d cone = x * x.transpose() - (x.squaredNorm() - radius * radius) * Eigen::Matrix3d::Identity();
  cv::Mat mask(k.height, k.width, CV_8UC1);
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      mask.at<unsigned char>(v, u) = (d.dot(cone * d) >= 0 && d.dot(x) > 0) ? 255 : 0;
    }
  }
  return mask;
}

double IoU(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat inter, uni;
  cv::bitwise_and(a, b, inter);
  cv::bitwise_or(a, b, uni);
  return static_cast<double>(cv::countNonZero(inter)) / std::max(1, cv::countNonZero(uni));
}

TEST(Renderer, SphereMaskMatchesAnalyticConicAt640x480) {
  const double radius = 0.05;
  Scene scene;
  scene.object = MakeObject("sphere", [] {
    ObjectOptions o;
    o.resolution = 256;  // fine tessellation: inscribed mesh within 8e-5 r of the sphere
    return o;
  }());
  const Eigen::Vector3d center(0, 0, radius);
  const Renderer renderer(scene);
  const CameraIntrinsics k = DefaultIntrinsics(640, 480, 800);
  // Top view and an off-centre low view (the ellipse is then clearly not a circle).
  StationOptions so;
  so.n1 = 0;
  so.n2 = 1;
  so.alpha2_deg = 70;
  auto stations = PaperStations(so, Eigen::Vector3d(0.03, 0.02, 0.02));  // centre off the sphere's
  ASSERT_EQ(stations.size(), 2u);
  for (const auto& s : stations) {
    SCOPED_TRACE(s.name);
    const RenderedView view = renderer.RenderView({k, s.cam_from_world});
    ASSERT_EQ(view.mask.rows, 480);
    ASSERT_EQ(view.mask.cols, 640);
    const cv::Mat truth = AnalyticSphereMask(k, s.cam_from_world, center, radius);
    ASSERT_GT(cv::countNonZero(truth), 10000);
    const double iou = IoU(view.mask, truth);
    EXPECT_GE(iou, 0.995);
    RecordProperty("iou_" + s.name, std::to_string(iou));
    std::printf("sphere mask IoU (%s): %.5f\n", s.name.c_str(), iou);
    EXPECT_EQ(static_cast<int>(view.object_pixels), cv::countNonZero(view.mask));
  }
}

TEST(Renderer, DistortedCameraMaskFollowsDistortedProjection) {
  // With radial distortion the sphere's centre and its silhouette points, projected with the
  // forward (closed-form) distortion model, fall inside / on the edge of the rendered mask.
  const double radius = 0.05;
  Scene scene;
  scene.object = MakeSphereMesh(radius, 128);
  for (auto& v : scene.object.vertices) v.z() += radius;
  const Renderer renderer(scene);
  CameraIntrinsics k = DefaultIntrinsics(160, 120, 200);
  k.distortion = {-0.25, 0.08, 0.0, 0.0, 0.0};
  // Look beside the sphere so that it appears off-centre, where distortion moves it.
  const Rigid3d cam_from_world = LookAtStation(Eigen::Vector3d(0.0, -0.3, 0.3), Eigen::Vector3d(0.1, 0.0, radius));
  const Camera camera{k, cam_from_world};
  const RenderedView view = renderer.RenderView(camera);
  const cv::Mat truth = AnalyticSphereMask(k, cam_from_world, Eigen::Vector3d(0, 0, radius), radius);
  // Barrel distortion shrinks the image toward the centre: the distorted mask differs from the
  // undistorted conic; the test checks it is the conic mapped through the distortion.
  int agree = 0, total = 0;
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector2d n = k.NormalizedFromImage(Eigen::Vector2d(u, v));
      const Eigen::Vector2d back = k.ImageFromNormalized(n);
      if ((back - Eigen::Vector2d(u, v)).norm() > 1e-6) continue;  // outside the invertible zone
      const Eigen::Vector3d x = cam_from_world * Eigen::Vector3d(0, 0, radius);
      const Eigen::Vector3d d(n.x(), n.y(), 1.0);
      const double c = d.dot(x) / (d.norm() * x.norm());
      const bool inside = c > 0 && std::acos(std::min(1.0, c)) < std::asin(radius / x.norm()) - 2e-4;
      const bool outside = c <= 0 || std::acos(std::min(1.0, c)) > std::asin(radius / x.norm()) + 2e-4;
      if (!inside && !outside) continue;  // within the tessellation band
      ++total;
      agree += (view.mask.at<unsigned char>(v, u) != 0) == inside;
    }
  }
  EXPECT_GT(total, 15000);
  EXPECT_EQ(agree, total);
  cv::Mat changed;
  cv::bitwise_xor(view.mask, truth, changed);
  EXPECT_GT(cv::countNonZero(changed), 30);  // distortion does move the silhouette
}

TEST(Renderer, DepthOfTableAndSphereTop) {
  const double radius = 0.05;
  Scene scene;
  scene.object = MakeObject("sphere", {});
  const Renderer renderer(scene);
  const CameraIntrinsics k = DefaultIntrinsics(64, 48, 80);
  const Rigid3d top = LookAtStation(Eigen::Vector3d(0, 0, 0.45), Eigen::Vector3d(0, 0, radius));
  RenderOptions options;
  options.with_depth = true;
  const RenderedView view = renderer.RenderView({k, top}, options);
  // Looking straight down from 0.45 m: the table is at camera depth 0.45 everywhere, the
  // sphere's top (a vertex, the pole) at 0.45 - 0.1.
  EXPECT_NEAR(view.depth.at<float>(0, 0), 0.45, 1e-6);
  EXPECT_NEAR(view.depth.at<float>(47, 63), 0.45, 1e-6);
  EXPECT_EQ(view.mask.at<unsigned char>(0, 0), 0);
  // Pixel nearest to the principal point (31.5, 23.5): within a few um of the pole.
  EXPECT_NEAR(view.depth.at<float>(23, 31), 0.35, 2e-4);
  EXPECT_EQ(view.mask.at<unsigned char>(23, 31), 255);
}

TEST(Renderer, ThreadsGiveIdenticalImages) {
  Scene scene;
  scene.object = MakeObject("torus", {});
  scene.texture.kind = TextureKind::kNoise;
  const Renderer renderer(scene);
  const CameraIntrinsics k = DefaultIntrinsics(96, 72, 120);
  const auto stations = PaperStations({}, Eigen::Vector3d(0, 0, 0.02));
  RenderOptions one, all;
  one.threads = 1;
  const RenderedView a = renderer.RenderView({k, stations[3].cam_from_world}, one);
  const RenderedView b = renderer.RenderView({k, stations[3].cam_from_world}, all);
  EXPECT_EQ(cv::norm(a.image, b.image, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.mask, b.mask, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::countNonZero(a.mask), 100);
}

TEST(Renderer, SupersamplingSmoothsEdgesButKeepsTheExactMask) {
  Scene scene;
  scene.object = MakeObject("cube", {});
  scene.table_rgb = {0.1, 0.1, 0.1};
  scene.object_rgb = {0.9, 0.9, 0.9};
  const Renderer renderer(scene);
  const CameraIntrinsics k = DefaultIntrinsics(80, 60, 100);
  const Rigid3d top = LookAtStation(Eigen::Vector3d(0.01, 0.005, 0.4), Eigen::Vector3d(0.01, 0.005, 0.04));
  RenderOptions plain, aa;
  aa.supersampling = 3;
  const RenderedView a = renderer.RenderView({k, top}, plain);
  const RenderedView b = renderer.RenderView({k, top}, aa);
  EXPECT_EQ(cv::norm(a.mask, b.mask, cv::NORM_INF), 0.0);
  EXPECT_EQ(b.rays_cast, 80u * 60u * 10u);
  // Plain rendering has two grey levels (lit top face and table); antialiased edge pixels take
  // values in between.
  cv::Mat grey_a, grey_b;
  cv::extractChannel(a.image, grey_a, 0);
  cv::extractChannel(b.image, grey_b, 0);
  double lo, hi;
  cv::minMaxLoc(grey_a, &lo, &hi);
  int between_a = 0, between_b = 0;
  for (int v = 0; v < 60; ++v)
    for (int u = 0; u < 80; ++u) {
      between_a += grey_a.at<unsigned char>(v, u) > lo + 5 && grey_a.at<unsigned char>(v, u) < hi - 5;
      between_b += grey_b.at<unsigned char>(v, u) > lo + 5 && grey_b.at<unsigned char>(v, u) < hi - 5;
    }
  EXPECT_EQ(between_a, 0);
  EXPECT_GT(between_b, 40);  // the square's outline
}

TEST(Renderer, TorusHoleIsSeenFromTheTop) {
  Scene scene;
  scene.object = MakeObject("torus", {});  // major 0.05, minor 0.02, resting on z = 0
  const Renderer renderer(scene);
  const CameraIntrinsics k = DefaultIntrinsics(65, 65, 100);
  const Rigid3d top = LookAtStation(Eigen::Vector3d(0, 0, 0.4), Eigen::Vector3d(0, 0, 0.02));
  const RenderedView view = renderer.RenderView({k, top});
  EXPECT_EQ(view.mask.at<unsigned char>(32, 32), 0);  // the hole: table seen through it
  // A pixel over the tube (x = 0.05 at depth ~0.36 from the tube top: ~14 px from centre).
  EXPECT_EQ(view.mask.at<unsigned char>(32, 32 + 14), 255);
}

TEST(Renderer, WatertightRaysThroughVerticesAndEdges) {
  // Rays aimed at every vertex and edge midpoint of a closed mesh must hit it: a ray through a
  // shared edge or vertex may not slip between the triangles (exact predicates).
  Scene scene;
  scene.object = MakeObject("torus", [] {
    ObjectOptions o;
    o.resolution = 48;
    return o;
  }());
  const Renderer renderer(scene);
  const Eigen::Vector3d eye(0.013, -0.021, 0.4);
  int misses = 0, rays = 0;
  const auto& m = scene.object;
  for (const auto& f : m.faces) {
    // Only faces seen clearly from the front: a ray grazing the silhouette may legitimately
    // miss by rounding of its direction.
    const Eigen::Vector3d n = (m.vertices[f[1]] - m.vertices[f[0]]).cross(m.vertices[f[2]] - m.vertices[f[0]]).normalized();
    if (n.dot((eye - m.vertices[f[0]]).normalized()) < 0.3) continue;
    for (int k = 0; k < 3; ++k) {
      for (const Eigen::Vector3d& target : {m.vertices[f[k]], Eigen::Vector3d(0.5 * (m.vertices[f[k]] + m.vertices[f[(k + 1) % 3]]))}) {
        const auto hit = renderer.CastObject({eye, (target - eye).normalized()});
        ++rays;
        if (!hit || hit->distance > (target - eye).norm() + 1e-9) {
          ++misses;
          if (misses < 40) std::printf("miss: hit=%d d=%.12g target=%.12g at %g %g %g\n", hit ? 1 : 0, hit ? hit->distance : 0.0, (target - eye).norm(), target.x(), target.y(), target.z());
        }
      }
    }
  }
  EXPECT_GT(rays, 3000);
  EXPECT_EQ(misses, 0) << "of " << rays << " rays";
}

TEST(Renderer, MaskHasNoPinholes) {
  Scene scene;
  scene.object = MakeObject("torus", {});
  const Renderer renderer(scene);
  const CameraIntrinsics k = DefaultIntrinsics(320, 240, 400);
  const auto stations = PaperStations({}, Eigen::Vector3d(0, 0, 0.02));
  for (std::size_t i : {0, 1, 6}) {
    const cv::Mat mask = renderer.RenderView({k, stations[i].cam_from_world}).mask;
    int pinholes = 0;
    for (int v = 1; v + 1 < mask.rows; ++v)
      for (int u = 1; u + 1 < mask.cols; ++u)
        pinholes += mask.at<unsigned char>(v, u) == 0 && mask.at<unsigned char>(v - 1, u) && mask.at<unsigned char>(v + 1, u) &&
                    mask.at<unsigned char>(v, u - 1) && mask.at<unsigned char>(v, u + 1);
    EXPECT_EQ(pinholes, 0) << stations[i].name;
  }
}

TEST(Renderer, GaussianNoiseHasRequestedSigma) {
  Scene scene;
  scene.object = MakeObject("cube", {});
  scene.table_rgb = {0.5, 0.5, 0.5};  // mid grey: no clipping at 0 or 255
  scene.show_table = true;
  const Renderer renderer(scene);
  const CameraIntrinsics k = DefaultIntrinsics(200, 150, 100);
  const Rigid3d top = LookAtStation(Eigen::Vector3d(0.5, 0, 0.4), Eigen::Vector3d(0.5, 0, 0));
  RenderOptions clean, noisy;
  noisy.noise_sigma = 6.0;
  noisy.noise_seed = 3;
  const RenderedView a = renderer.RenderView({k, top}, clean);
  const RenderedView b = renderer.RenderView({k, top}, noisy);
  cv::Mat diff;
  cv::subtract(b.image, a.image, diff, cv::noArray(), CV_32F);
  cv::Scalar mean, stddev;
  cv::meanStdDev(diff.reshape(1), mean, stddev);
  EXPECT_NEAR(mean[0], 0.0, 0.1);
  EXPECT_NEAR(stddev[0], 6.0, 0.25);  // integer rounding adds ~1/12 variance
  EXPECT_EQ(cv::norm(a.mask, b.mask, cv::NORM_INF), 0.0);  // masks stay exact
}

TEST(Renderer, CastObjectHitsSphereAtAnalyticDistance) {
  Scene scene;
  scene.object = MakeSphereMesh(0.05, 128);
  const Renderer renderer(scene);
  const auto hit = renderer.CastObject({Eigen::Vector3d(0.3, 0.01, 0.02), Eigen::Vector3d(-1, 0, 0)});
  ASSERT_TRUE(hit.has_value());
  const double truth = 0.3 - std::sqrt(0.05 * 0.05 - 0.01 * 0.01 - 0.02 * 0.02);
  // Inscribed facets lie within about r (1 - cos^2(pi / 128)) = 3.0e-5 of the sphere (the
  // centre of a quad spanning pi/64 in both azimuth and polar angle).
  EXPECT_GE(hit->distance, truth - 1e-12);
  EXPECT_NEAR(hit->distance, truth, 3.5e-5);
  const Eigen::Vector3d radial = hit->point.normalized();  // the sphere's normal at the hit
  EXPECT_NEAR((hit->normal - radial).norm(), 0.0, 0.01);
  EXPECT_FALSE(renderer.CastObject({Eigen::Vector3d(0.3, 0.06, 0), Eigen::Vector3d(-1, 0, 0)}).has_value());
}

}  // namespace
}  // namespace fvg

namespace fvg {
namespace {

TEST(Renderer, DegenerateFacesAreIgnoredAndEmptyScenesRejected) {
  Scene scene;
  scene.object = MakeObject("cube", {});
  const int base = static_cast<int>(scene.object.vertices.size());
  scene.object.vertices.push_back({0.0, 0.0, 0.2});
  scene.object.vertices.push_back({0.01, 0.0, 0.2});
  scene.object.vertices.push_back({0.02, 0.0, 0.2});  // collinear: zero area
  scene.object.faces.push_back({base, base + 1, base + 2});
  const Renderer renderer(scene);
  const auto hit = renderer.CastObject({Eigen::Vector3d(0.001, 0.002, 0.5), Eigen::Vector3d(0, 0, -1)});
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->distance, 0.5 - 0.08, 1e-12);  // the cube's top, not the degenerate face
  Scene empty;
  EXPECT_THROW(Renderer{empty}, std::exception);
}

}  // namespace
}  // namespace fvg

namespace fvg {
namespace {

TEST(Renderer, ShadowOfACubeFallsWhereTheLightIsBlocked) {
  Scene scene;
  scene.object = MakeObject("cube", {});  // [-0.04, 0.04]^2 x [0, 0.08]
  scene.light_direction = {1.0, 0.0, 1.0};  // 45 deg from +x: the shadow lies on -x side
  scene.table_rgb = {0.5, 0.5, 0.5};
  scene.shadows = true;
  const Renderer renderer(scene);
  const CameraIntrinsics k = DefaultIntrinsics(101, 101, 100);
  const Rigid3d top = LookAtStation(Eigen::Vector3d(0, 0, 1.0), Eigen::Vector3d(0, 0, 0));
  const cv::Mat image = renderer.RenderView({k, top}).image;
  // Table point at world (x, y): pixel (50 + 100 x, 50 - 100 y) (image up = +y world).
  auto grey = [&](double x, double y) {
    return image.at<cv::Vec3b>(static_cast<int>(std::lround(50 - 100 * y)), static_cast<int>(std::lround(50 + 100 * x)))[0];
  };
  // The cube's top (z = 0.08) casts the shadow square shifted by 0.08 toward -x: x in [-0.12, -0.04].
  const double lit = std::lround(255 * 0.5 * (0.45 + 0.55 * std::sqrt(0.5)));
  const double dark = std::lround(255 * 0.5 * 0.45);
  EXPECT_NEAR(grey(-0.08, 0.0), dark, 1.0);
  EXPECT_NEAR(grey(-0.16, 0.0), lit, 1.0);
  EXPECT_NEAR(grey(0.08, 0.0), lit, 1.0);
  EXPECT_NEAR(grey(-0.08, 0.08), lit, 1.0);
}

}  // namespace
}  // namespace fvg
