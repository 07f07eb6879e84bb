#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "fvg/core/error.h"
#include "fvg/hull/exact_hull.h"
#include "fvg/hull/voxel_carving.h"
#include "fvg_test.h"
#include "mesh_match.h"
#include "synthetic_views.h"

namespace fvg {
namespace {

using testing::BoxMask;
using testing::SphereMask;
using testing::Stations;

constexpr double kRadius = 0.05;
const Eigen::Vector3d kCenter(0.01, -0.02, 0.06);

// kOutside by default: the corefinement reference of `inside` views subtracts large background
// frusta and is too slow for unit tests.
std::vector<ViewPolygons> SphereViews(int n1, int n2, OutsideImagePolicy policy = OutsideImagePolicy::kOutside,
                                      std::vector<Camera>* cams_out = nullptr, double perturb_px = 1e-5) {
  // The paper's stations plus one camera from below (so that the hull is bounded near the sphere).
  // Small images keep the tests fast (the corefinement reference dominates).
  auto cams = Stations(kCenter, 0.4, n1, n2, 100, 75, 125.0);
  cams.push_back(testing::MakeCamera(kCenter - Eigen::Vector3d(0, 0, 0.4), kCenter, 100, 75, 125.0, Eigen::Vector3d::UnitY()));
  std::vector<ViewPolygons> views;
  SilhouettePolygonOptions opt;
  opt.outside_image = policy;
  opt.perturb_px = perturb_px;
  for (const Camera& c : cams) views.push_back(PolygonsFromMask(c, SphereMask(c, kCenter, kRadius), opt));
  if (cams_out) *cams_out = cams;
  return views;
}

// Distance (pixels) from a projected point to the nearest polygon edge of a view.
double DistanceToPolygonsPx(const ViewPolygons& v, const Eigen::Vector3d& X) {
  const auto px = v.camera.ProjectWorld(X);
  if (!px) return 1e9;
  double best = 1e9;
  for (const HullPolygon& p : v.polygons)
    for (std::size_t k = 0; k < p.points.size(); ++k) {
      const Eigen::Vector2d a = p.points[k], b = p.points[(k + 1) % p.points.size()];
      const double t = std::clamp((*px - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      best = std::min(best, (*px - a - t * (b - a)).norm());
    }
  return best;
}

TEST(ExactHull, SphereFromStationsContainsTheSphereAndIsClosed) {
  const auto views = SphereViews(1, 3, OutsideImagePolicy::kOutside);
  const AxisBox box = AxisBox::AroundSphere(kCenter, 2.0 * kRadius);
  ExactHullSummary s;
  const TriangleMesh mesh = ComputeExactVisualHull(views, box, {}, &s);
  ASSERT_TRUE(s.Ok()) << s.message;
  EXPECT_TRUE(mesh.IsClosed());
  EXPECT_EQ(mesh.CountNonManifoldOrBoundaryEdges(), 0u);
  const double sphere_volume = 4.0 / 3.0 * M_PI * std::pow(kRadius, 3);
  // The hull contains the sphere (polygons lie at most ~0.75 px inside the true outline, ~0.2 mm here).
  EXPECT_GT(s.volume, 0.97 * sphere_volume);
  EXPECT_LT(s.volume, 1.6 * sphere_volume);
  const double px_at_object = 0.4 / 125.0;  // metres per pixel at the object's distance
  for (const auto& v : mesh.vertices) EXPECT_GT((v - kCenter).norm(), kRadius - 1.0 * px_at_object);
  // Every hull vertex lies on the cone of some silhouette boundary: it projects onto a polygon
  // edge of at least one view (and no vertex lies on the box, which is far away).
  for (const auto& v : mesh.vertices) {
    double best = 1e9;
    for (const auto& view : views) best = std::min(best, DistanceToPolygonsPx(view, v));
    EXPECT_LT(best, 1e-6);
    EXPECT_GT((v - box.min).minCoeff(), 1e-6);
    EXPECT_GT((box.max - v).minCoeff(), 1e-6);
  }
}

// A box three radii wide: the hull of few views is long, more views cut it down towards the sphere.
TEST(ExactHull, SphereVolumeDecreasesTowardTheSphereWithMoreViews) {
  const AxisBox box = AxisBox::AroundSphere(kCenter, 3.0 * kRadius);
  const double sphere_volume = 4.0 / 3.0 * M_PI * std::pow(kRadius, 3);
  double previous = 1e9;
  for (auto [n1, n2] : std::vector<std::pair<int, int>>{{1, 3}, {2, 4}}) {
    ExactHullSummary s;
    ComputeExactVisualHull(SphereViews(n1, n2), box, {}, &s);
    ASSERT_TRUE(s.Ok()) << s.message;
    EXPECT_LT(s.volume, previous + 1e-12);
    EXPECT_GT(s.volume, 0.97 * sphere_volume);
    previous = s.volume;
  }
  EXPECT_LT(previous, 1.5 * sphere_volume);
}

TEST(ExactHull, CubeFromThreeFarOrthogonalViewsIsTheCube) {
  const Eigen::Vector3d lo(-0.02, -0.02, 0.0), hi(0.02, 0.02, 0.04), c = 0.5 * (lo + hi);
  // Far cameras with long focal lengths: nearly orthographic; 40 mm cube over ~170 px.
  const double dist = 20.0, f = 85000.0;
  std::vector<Camera> cams{testing::MakeCamera(c + Eigen::Vector3d(dist, 0, 0), c, 240, 240, f),
                           testing::MakeCamera(c + Eigen::Vector3d(0, dist, 0), c, 240, 240, f),
                           testing::MakeCamera(c + Eigen::Vector3d(0, 0, dist), c, 240, 240, f, Eigen::Vector3d::UnitY())};
  std::vector<ViewPolygons> views;
  // Outside the image counts as outside: the box around the cube is larger than the images.
  for (const auto& cam : cams)
    views.push_back(PolygonsFromMask(cam, BoxMask(cam, lo, hi), SilhouettePolygonOptions{0.5, OutsideImagePolicy::kOutside, 0.0}));
  ExactHullSummary s;
  const TriangleMesh mesh = ComputeExactVisualHull(views, AxisBox{lo - Eigen::Vector3d::Constant(0.01), hi + Eigen::Vector3d::Constant(0.01)}, {}, &s);
  ASSERT_TRUE(s.Ok()) << s.message;
  const double cube_volume = std::pow(0.04, 3);
  const double px = dist / f;  // ~0.24 mm per pixel
  // Polygons lie 0.25 px inside the pixel-edge outline plus the 0.5 px rasterisation error.
  EXPECT_NEAR(s.volume, cube_volume, 3.0 * 6.0 * 0.04 * 0.04 * px);
  for (const auto& v : mesh.vertices) {
    EXPECT_LT((v - hi).maxCoeff(), 1.0 * px);
    EXPECT_LT((lo - v).maxCoeff(), 1.0 * px);
  }
  EXPECT_EQ(mesh.CountNonManifoldOrBoundaryEdges(), 0u);
}

// The viewing-edge hull against the per-face reference on the same polygons and box: both
// closed, the same vertices (to 1e-9 of the scale) and volume.
TEST(ExactHull, ViewingEdgesAgreeWithFaces) {
  for (const OutsideImagePolicy policy : {OutsideImagePolicy::kOutside, OutsideImagePolicy::kInside}) {
    for (auto [n1, n2] : std::vector<std::pair<int, int>>{{1, 2}, {2, 3}}) {
      const auto views = SphereViews(n1, n2, policy);
      const AxisBox box = AxisBox::AroundSphere(kCenter, 1.5 * kRadius);
      ExactHullSummary fast, ref;
      ExactHullOptions o;
      const TriangleMesh a = ComputeExactVisualHullViewingEdges(views, box, o, &fast);
      const TriangleMesh b = ComputeExactVisualHullFaces(views, box, o, &ref);
      ASSERT_TRUE(fast.Ok()) << fast.message;
      ASSERT_TRUE(ref.Ok()) << ref.message;
      EXPECT_EQ(a.CountNonManifoldOrBoundaryEdges(), 0u);
      EXPECT_NEAR(fast.volume, ref.volume, 1e-9 * ref.volume) << ToString(policy) << " " << n1 << " " << n2;
      EXPECT_NEAR(fast.area, ref.area, 1e-9 * ref.area);
      EXPECT_EQ(testing::UnmatchedVertices(a, b, 1e-9 * 0.2), 0u);
    }
  }
}

// Exactly degenerate input: polygon vertices on the half-pixel lattice (no perturbation), so
// that edges of one view are collinear, and point-symmetric stations whose rays meet exactly
// (more than three planes through one point, rays of two views crossing). The per-face
// algorithm leaves open edges on such input (6 on SphereViews(1, 2)); the viewing-edge hull is
// closed by construction (perturbed predicates) and has the corefinement's volume and area
// (the perturbation shrinks the planes, so zero-thickness parts vanish as in the regularised
// corefinement, and pinched faces are triangulated without folds).
TEST(ExactHull, ViewingEdgesClosedOnExactlyDegenerateInput) {
  for (auto [n1, n2] : std::vector<std::pair<int, int>>{{1, 2}, {2, 4}}) {
    const auto views = SphereViews(n1, n2, OutsideImagePolicy::kOutside, nullptr, 0.0);
    const AxisBox box = AxisBox::AroundSphere(kCenter, 1.5 * kRadius);
    ExactHullSummary fast, slow;
    const TriangleMesh a = ComputeExactVisualHullViewingEdges(views, box, {}, &fast);
    ComputeExactVisualHullCorefinement(views, box, true, &slow);
    ASSERT_TRUE(fast.Ok()) << fast.message;
    ASSERT_TRUE(slow.Ok()) << slow.message;
    EXPECT_EQ(a.CountNonManifoldOrBoundaryEdges(), 0u);
    EXPECT_GT(fast.perturbed_predicates, 0u) << "the input is meant to be degenerate";
    EXPECT_NEAR(fast.volume, slow.volume, 1e-9 * slow.volume) << n1 << " " << n2;
    EXPECT_NEAR(fast.area, slow.area, 1e-9 * slow.area) << n1 << " " << n2;
  }
  // The `inside` policy (frustum planes, complements of background polygons), closed.
  for (auto [n1, n2] : std::vector<std::pair<int, int>>{{1, 3}, {2, 3}}) {
    const auto views = SphereViews(n1, n2, OutsideImagePolicy::kInside, nullptr, 0.0);
    ExactHullSummary fast;
    const TriangleMesh a = ComputeExactVisualHullViewingEdges(views, AxisBox::AroundSphere(kCenter, 1.5 * kRadius), {}, &fast);
    ASSERT_TRUE(fast.Ok()) << fast.message;
    EXPECT_EQ(a.CountNonManifoldOrBoundaryEdges(), 0u);
    const double sphere_volume = 4.0 / 3.0 * M_PI * std::pow(kRadius, 3);
    EXPECT_GT(fast.volume, 0.97 * sphere_volume);
    EXPECT_LT(fast.volume, 1.6 * sphere_volume);
  }
}

// The per-face algorithm against the corefinement reference on the same polygons and box: both
// closed, volumes and areas equal up to rounding of the output coordinates.
TEST(ExactHull, FacesAgreeWithCorefinement) {
  for (auto policy : {OutsideImagePolicy::kOutside}) {
    const auto views = SphereViews(1, 2, policy);
    const AxisBox box = AxisBox::AroundSphere(kCenter, 1.5 * kRadius);
    ExactHullSummary fast, slow;
    const TriangleMesh a = ComputeExactVisualHullFaces(views, box, 1, &fast);
    const TriangleMesh b = ComputeExactVisualHullCorefinement(views, box, true, &slow);
    ASSERT_TRUE(slow.Ok()) << slow.message;
    ASSERT_TRUE(fast.Ok()) << fast.message;
    EXPECT_EQ(a.CountNonManifoldOrBoundaryEdges(), 0u);
    EXPECT_NEAR(fast.volume, slow.volume, 1e-9 * slow.volume) << ToString(policy);
    EXPECT_NEAR(fast.area, slow.area, 1e-9 * slow.area) << ToString(policy);
    EXPECT_LT((a.BoundingMin() - b.BoundingMin()).norm(), 1e-6);
    EXPECT_LT((a.BoundingMax() - b.BoundingMax()).norm(), 1e-6);
    // The public entry point (the viewing-edge algorithm) gives the same closed mesh.
    ExactHullSummary def;
    ComputeExactVisualHull(views, box, {}, &def);
    EXPECT_TRUE(def.Ok()) << def.message;
    EXPECT_EQ(def.algorithm, ExactHullAlgorithm::kViewingEdges) << def.message;
    EXPECT_NEAR(def.volume, slow.volume, 1e-9 * slow.volume);
    EXPECT_NEAR(def.area, slow.area, 1e-9 * slow.area);
  }
}

// The per-face mesh itself (no fallback) is closed, also for views with exactly opposite
// cameras (top / bottom, the two 80-degree rings), where more than three cone planes meet in
// one point; its volume lies between the sphere's and the corefinement reference's bounds.
TEST(ExactHull, FacesAlgorithmIsClosed) {
  const auto views = SphereViews(2, 3, OutsideImagePolicy::kOutside);
  ExactHullSummary fast;
  const TriangleMesh mesh = ComputeExactVisualHullFaces(views, AxisBox::AroundSphere(kCenter, 1.5 * kRadius), 1, &fast);
  EXPECT_TRUE(fast.Ok()) << fast.message;
  EXPECT_TRUE(mesh.IsClosed());
  const double sphere_volume = 4.0 / 3.0 * M_PI * std::pow(kRadius, 3);
  EXPECT_GT(fast.volume, 0.97 * sphere_volume);
  EXPECT_LT(fast.volume, 1.5 * sphere_volume);
}

// The same with the `inside` outside-image policy (regions are complements of background
// contours, cut by the image frusta).
// The direct exact points (evaluated from the input doubles with Mpzf) and CGAL's lazy
// construction DAGs are two evaluations of the same rationals: the meshes must be identical to
// the last bit (vertex identification across faces relies on it), on exactly opposite cameras
// (many planes through one point) and with the border-touching `inside` policy.
TEST(ExactHull, DirectExactPointsGiveTheSameMeshAsLazyConstructions) {
  for (const OutsideImagePolicy policy : {OutsideImagePolicy::kOutside, OutsideImagePolicy::kInside}) {
    const auto views = SphereViews(2, 3, policy);
    const AxisBox box = AxisBox::AroundSphere(kCenter, 1.5 * kRadius);
    ExactHullOptions direct, lazy;
    lazy.direct_exact_points = false;
    ExactHullSummary sd, sl;
    const TriangleMesh a = ComputeExactVisualHullFaces(views, box, direct, &sd);
    const TriangleMesh b = ComputeExactVisualHullFaces(views, box, lazy, &sl);
    ASSERT_TRUE(sd.Ok()) << sd.message;
    ASSERT_TRUE(sl.Ok()) << sl.message;
    EXPECT_EQ(sd.open_edges, 0u);
    ASSERT_EQ(a.vertices.size(), b.vertices.size());
    EXPECT_EQ(a.faces.size(), b.faces.size());
    auto sorted = [](const TriangleMesh& m) {
      std::vector<std::array<double, 3>> v;
      for (const Eigen::Vector3d& p : m.vertices) v.push_back({p.x(), p.y(), p.z()});
      std::sort(v.begin(), v.end());
      return v;
    };
    EXPECT_TRUE(sorted(a) == sorted(b));
    EXPECT_EQ(sd.volume, sl.volume);
  }
}

TEST(ExactHull, FacesAlgorithmIsClosedWithInsidePolicy) {
  const auto views = SphereViews(1, 3, OutsideImagePolicy::kInside);
  ExactHullSummary fast;
  const TriangleMesh mesh = ComputeExactVisualHullFaces(views, AxisBox::AroundSphere(kCenter, 1.5 * kRadius), 1, &fast);
  EXPECT_TRUE(fast.Ok()) << fast.message;
  const double sphere_volume = 4.0 / 3.0 * M_PI * std::pow(kRadius, 3);
  EXPECT_GT(fast.volume, 0.97 * sphere_volume);
  EXPECT_LT(fast.volume, 1.6 * sphere_volume);
}

// Silhouettes cut by the image border with the `inside` policy (the object goes on outside the
// image): 40x30 images of a sphere ~31 px across. The region continues beyond the border (no
// zero-width background strip along the padded border, the Middlebury-dino defect); the per-face
// mesh is closed and contains the sphere.
TEST(ExactHull, FacesAlgorithmIsClosedWhenSilhouettesTouchTheBorder) {
  auto cams = Stations(kCenter, 0.4, 1, 3, 40, 30, 125.0);
  cams.push_back(testing::MakeCamera(kCenter - Eigen::Vector3d(0, 0, 0.4), kCenter, 40, 30, 125.0, Eigen::Vector3d::UnitY()));
  std::vector<ViewPolygons> views;
  for (const Camera& c : cams) {
    views.push_back(PolygonsFromMask(c, SphereMask(c, kCenter, kRadius), SilhouettePolygonOptions{0.5, OutsideImagePolicy::kInside, 0.0}));
    ASSERT_TRUE(views.back().touches_border);
  }
  ExactHullSummary fast;
  const TriangleMesh mesh = ComputeExactVisualHullFaces(views, AxisBox::AroundSphere(kCenter, 1.5 * kRadius), 1, &fast);
  EXPECT_TRUE(fast.Ok()) << fast.message;
  EXPECT_EQ(mesh.CountNonManifoldOrBoundaryEdges(), 0u);
  const double sphere_volume = 4.0 / 3.0 * M_PI * std::pow(kRadius, 3);
  EXPECT_GT(fast.volume, 0.97 * sphere_volume);
  EXPECT_LT(fast.volume, std::pow(3.0 * kRadius, 3));
}

TEST(ExactHull, ParallelEqualsSerial) {
  const auto views = SphereViews(1, 2);
  const AxisBox box = AxisBox::AroundSphere(kCenter, 2.0 * kRadius);
  ExactHullSummary a, b;
  ExactHullOptions o;
  const TriangleMesh m1 = ComputeExactVisualHull(views, box, o, &a);
  o.num_threads = 2;
  const TriangleMesh m2 = ComputeExactVisualHull(views, box, o, &b);
  EXPECT_EQ(m1.faces.size(), m2.faces.size());
  EXPECT_NEAR(a.volume, b.volume, 1e-12 * a.volume);
}

TEST(ExactHull, BoxCutsTheHull) {
  // Two views only: the hull is long; a small box cuts it and its faces close the mesh.
  auto views = SphereViews(1, 0);
  const AxisBox box = AxisBox::AroundSphere(kCenter, 0.6 * kRadius);
  ExactHullSummary s, slow;
  ComputeExactVisualHull(views, box, {}, &s);
  ASSERT_TRUE(s.Ok()) << s.message;
  ExactHullOptions o;
  o.algorithm = ExactHullAlgorithm::kCorefinement;
  ComputeExactVisualHull(views, box, o, &slow);
  ASSERT_TRUE(slow.Ok()) << slow.message;
  EXPECT_NEAR(s.volume, slow.volume, 1e-9 * slow.volume);
  EXPECT_LE(s.volume, std::pow(1.2 * kRadius, 3) * (1 + 1e-12));
}

TEST(ExactHull, DisjointSilhouettesGiveAnEmptyResultWithAMessage) {
  std::vector<Camera> cams;
  auto views = SphereViews(2, 0, OutsideImagePolicy::kOutside, &cams);
  // Replace one view's silhouette by a sphere far from the others.
  views[1] = PolygonsFromMask(cams[1], SphereMask(cams[1], kCenter + Eigen::Vector3d(0.0, 0.0, 0.3) , 0.01),
                              SilhouettePolygonOptions{0.5, OutsideImagePolicy::kOutside, 0.0});
  ExactHullSummary s;
  const TriangleMesh mesh = ComputeExactVisualHull(views, AxisBox::AroundSphere(kCenter, 2 * kRadius), {}, &s);
  EXPECT_TRUE(mesh.empty());
  EXPECT_EQ(s.status, ExactHullStatus::kEmpty);
  EXPECT_NE(s.message.find("empty"), std::string::npos);
}

TEST(ExactHull, EmptyMaskGivesAnEmptyResult) {
  std::vector<Camera> cams;
  auto views = SphereViews(2, 0, OutsideImagePolicy::kOutside, &cams);
  views[0] = PolygonsFromMask(cams[0], cv::Mat(75, 100, CV_8UC1, cv::Scalar(0)),
                              SilhouettePolygonOptions{0.5, OutsideImagePolicy::kOutside, 0.0});
  ExactHullSummary s;
  const TriangleMesh mesh = ComputeExactVisualHull(views, AxisBox::AroundSphere(kCenter, 2 * kRadius), {}, &s);
  EXPECT_TRUE(mesh.empty());
  EXPECT_EQ(s.status, ExactHullStatus::kEmpty);
  EXPECT_NE(s.message.find("view 0"), std::string::npos);
}

TEST(ExactHull, InvalidInputThrows) {
  const auto views = SphereViews(1, 0);
  EXPECT_THROW(ComputeExactVisualHull(views, AxisBox{}, {}), Error);
  EXPECT_THROW(ComputeExactVisualHull({}, AxisBox::AroundSphere(kCenter, 1.0), {}), Error);
  EXPECT_THROW(PolygonsFromMask(views[0].camera, cv::Mat(10, 10, CV_8UC1, cv::Scalar(0))), Error);
}

TEST(VoxelCarving, SphereVolumeAndClosedSurface) {
  std::vector<Camera> cams;
  SphereViews(2, 3, OutsideImagePolicy::kInside, &cams);
  std::vector<cv::Mat> masks;
  for (const auto& c : cams) masks.push_back(SphereMask(c, kCenter, kRadius));
  VisualHullTest hull(cams, masks);
  VoxelCarvingOptions o;
  o.resolution = 40;
  o.refine_steps = 6;
  VoxelCarvingSummary s;
  const TriangleMesh mesh = CarveVoxels(hull, AxisBox::AroundSphere(kCenter, 1.5 * kRadius), o, &s);
  ASSERT_FALSE(mesh.empty());
  EXPECT_TRUE(s.closed);
  const double sphere_volume = 4.0 / 3.0 * M_PI * std::pow(kRadius, 3);
  EXPECT_GT(s.mesh_volume, 0.95 * sphere_volume);
  EXPECT_LT(s.mesh_volume, 1.35 * sphere_volume);
  // Exact hull of the same masks: the voxel surface approximates it.
  ExactHullSummary e;
  std::vector<ViewPolygons> views;
  for (std::size_t i = 0; i < cams.size(); ++i)
    views.push_back(PolygonsFromMask(cams[i], masks[i], SilhouettePolygonOptions{0.5, OutsideImagePolicy::kOutside, 0.0}));
  ComputeExactVisualHull(views, AxisBox::AroundSphere(kCenter, 1.5 * kRadius), {}, &e);
  EXPECT_NEAR(s.mesh_volume, e.volume, 0.06 * e.volume);
}

TEST(VoxelCarving, MarchingTetrahedraOfOneVoxelIsClosed) {
  std::vector<std::uint8_t> occ(27, 0);
  occ[13] = 1;  // centre of a 3x3x3 grid
  const TriangleMesh m = MarchingTetrahedra(occ, 3, 3, 3, Eigen::Vector3d::Zero(), 1.0);
  EXPECT_TRUE(m.IsClosed());
  EXPECT_GT(m.SignedVolume(), 0.0);
  // The surface vertices are edge midpoints around (1,1,1): every one at distance 0.5..0.87.
  for (const auto& v : m.vertices) {
    const double d = (v - Eigen::Vector3d(1, 1, 1)).norm();
    EXPECT_GE(d, 0.5 - 1e-12);
    EXPECT_LE(d, std::sqrt(3.0) / 2 + 1e-12);
  }
}

}  // namespace
}  // namespace fvg
