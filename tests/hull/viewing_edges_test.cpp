// The viewing-edge hull (the default exact hull) on renders of the default `fvg-render`
// objects, against the per-face and corefinement references; its input file; the status of the
// per-face algorithm's fallback; voxel carving's vertices on the hull.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "fvg/core/error.h"
#include "fvg/eval/metrics.h"
#include "fvg/hull/exact_hull.h"
#include "fvg/hull/hull_input.h"
#include "fvg/hull/voxel_carving.h"
#include "fvg/io/dataset.h"
#include "fvg/io/image_io.h"
#include "fvg/recon/sphere_setup.h"
#include "fvg/sim/render_dataset.h"
#include "fvg_test.h"
#include "mesh_match.h"
#include "synthetic_views.h"

namespace fvg {
namespace {

using testing::UnmatchedVertices;
using testing::VerticesWithoutMatch;

// A dataset as `fvg-render --object NAME` writes it (defaults: 13 paper stations at 640x480),
// loaded as `fvg-reconstruct --method exact-hull` loads it (masks, cameras, verified sphere).
struct Render {
  SphereSetup setup;
  AxisBox box;
};

Render RenderDefault(const std::string& object, const std::filesystem::path& dir) {
  RenderDatasetOptions options;
  options.progress = false;
  RenderObjectDataset(object, ObjectOptions{}, Scene{}, StationOptions{}, std::nullopt, options, dir);
  Render r;
  r.setup = PrepareSphereSetup(ReadDataset(dir), SphereSetupOptions{});
  r.box = AxisBox::AroundSphere(r.setup.sphere.center, r.setup.sphere.radius);
  return r;
}

std::vector<ViewPolygons> Polygons(const Render& r, OutsideImagePolicy policy) {
  SilhouettePolygonOptions po;
  po.outside_image = policy;
  std::vector<ViewPolygons> views;
  for (std::size_t i = 0; i < r.setup.cameras.size(); ++i) views.push_back(PolygonsFromMask(r.setup.cameras[i], r.setup.masks[i], po));
  return views;
}

double Scale(const AxisBox& box) { return std::max(box.min.cwiseAbs().maxCoeff(), box.max.cwiseAbs().maxCoeff()); }

// The default sphere render. With fvg-reconstruct's default policy (`ignore`, i.e. `inside` for
// the polygons) the viewing-edge hull is closed, and the per-face hull is not (37 open edges):
// it says so in its status instead of falling back silently, and apart from that defect the
// two agree (every viewing-edge vertex is a per-face vertex, the volumes within the defect).
// With the `outside` polygons both are closed and equal (vertices to 1e-9 of the scale, volume,
// area).
TEST(ViewingEdges, DefaultSphereRender) {
  testing::TempDir tmp;
  const Render r = RenderDefault("sphere", tmp.path());
  ExactHullOptions faces;
  faces.algorithm = ExactHullAlgorithm::kFaces;
  {
    const auto inside = Polygons(r, OutsideImagePolicy::kInside);
    ExactHullSummary ve, pf;
    const TriangleMesh a = ComputeExactVisualHull(inside, r.box, {}, &ve);
    ASSERT_EQ(ve.status, ExactHullStatus::kOk) << ve.message;
    EXPECT_EQ(a.CountNonManifoldOrBoundaryEdges(), 0u);
    const TriangleMesh b = ComputeExactVisualHull(inside, r.box, faces, &pf);
    if (pf.status != ExactHullStatus::kOk) {
      EXPECT_EQ(pf.status, ExactHullStatus::kNotClosed);
      EXPECT_GT(pf.open_edges, 0u);
      EXPECT_NE(pf.message.find("not closed"), std::string::npos) << pf.message;
    }
    EXPECT_EQ(VerticesWithoutMatch(a, b, 1e-9 * Scale(r.box)), 0u);
    EXPECT_LE(VerticesWithoutMatch(b, a, 1e-9 * Scale(r.box)), 2 * pf.open_edges);
    EXPECT_NEAR(ve.volume, pf.volume, 1e-4 * pf.volume);
  }
  const auto outside = Polygons(r, OutsideImagePolicy::kOutside);
  ExactHullSummary ve, ref;
  const TriangleMesh a = ComputeExactVisualHull(outside, r.box, {}, &ve);
  const TriangleMesh b = ComputeExactVisualHull(outside, r.box, faces, &ref);
  ASSERT_EQ(ve.status, ExactHullStatus::kOk) << ve.message;
  ASSERT_TRUE(ref.Ok()) << ref.message;
  EXPECT_EQ(UnmatchedVertices(a, b, 1e-9 * Scale(r.box)), 0u);
  EXPECT_NEAR(ve.volume, ref.volume, 1e-9 * ref.volume);
  EXPECT_NEAR(ve.area, ref.area, 1e-9 * ref.area);
}

// The default smooth-prism render (flat faces and rounded edges, so exactly parallel cone faces
// of different views): both policies, the same vertices and volume as the per-face reference.
TEST(ViewingEdges, DefaultSmoothPrismRender) {
  testing::TempDir tmp;
  const Render r = RenderDefault("smooth-prism", tmp.path());
  for (const OutsideImagePolicy policy : {OutsideImagePolicy::kInside, OutsideImagePolicy::kOutside}) {
    const auto views = Polygons(r, policy);
    ExactHullSummary ve, ref;
    const TriangleMesh a = ComputeExactVisualHull(views, r.box, {}, &ve);
    ExactHullOptions faces;
    faces.algorithm = ExactHullAlgorithm::kFaces;
    const TriangleMesh b = ComputeExactVisualHull(views, r.box, faces, &ref);
    ASSERT_EQ(ve.status, ExactHullStatus::kOk) << ve.message;
    ASSERT_TRUE(ref.Ok()) << ref.message;
    EXPECT_EQ(a.CountNonManifoldOrBoundaryEdges(), 0u);
    EXPECT_EQ(UnmatchedVertices(a, b, 1e-9 * Scale(r.box)), 0u) << ToString(policy);
    EXPECT_NEAR(ve.volume, ref.volume, 1e-9 * ref.volume) << ToString(policy);
  }
}

// A box inside every cone: the hull is the box (its corners are the only vertices, found from
// the box's edges, no viewing edge).
TEST(ViewingEdges, HullIsTheBoxWhenEveryConeContainsIt) {
  const Eigen::Vector3d c(0.01, -0.02, 0.06);
  auto cams = testing::Stations(c, 0.4, 1, 3, 100, 75, 125.0);
  std::vector<ViewPolygons> views;
  for (const Camera& cam : cams)
    views.push_back(PolygonsFromMask(cam, testing::SphereMask(cam, c, 0.05), SilhouettePolygonOptions{0.5, OutsideImagePolicy::kOutside, 0.0}));
  const AxisBox box = AxisBox::AroundSphere(c, 0.01);
  ExactHullSummary s;
  const TriangleMesh mesh = ComputeExactVisualHull(views, box, {}, &s);
  ASSERT_TRUE(s.Ok()) << s.message;
  EXPECT_EQ(s.viewing_edges, 12u);  // the box's edges
  EXPECT_EQ(mesh.vertices.size(), 8u);
  EXPECT_EQ(mesh.faces.size(), 12u);
  EXPECT_NEAR(s.volume, std::pow(0.02, 3), 1e-15);
}

// The input file gives back the same doubles: the same hull, bit for bit.
TEST(ViewingEdges, HullInputFileRoundTrip) {
  const Eigen::Vector3d c(0.01, -0.02, 0.06);
  auto cams = testing::Stations(c, 0.4, 1, 3, 100, 75, 125.0);
  std::vector<ViewPolygons> views;
  for (const Camera& cam : cams) views.push_back(PolygonsFromMask(cam, testing::SphereMask(cam, c, 0.05)));
  const AxisBox box = AxisBox::AroundSphere(c, 0.075);
  testing::TempDir tmp;
  WriteExactHullInput(tmp.path() / "in.json", views, box);
  const ExactHullInput back = ReadExactHullInput(tmp.path() / "in.json");
  ASSERT_EQ(back.views.size(), views.size());
  EXPECT_EQ(back.box.min, box.min);
  EXPECT_EQ(back.box.max, box.max);
  for (std::size_t i = 0; i < views.size(); ++i) {
    ASSERT_EQ(back.views[i].polygons.size(), views[i].polygons.size());
    EXPECT_EQ(back.views[i].inverted, views[i].inverted);
    EXPECT_EQ(back.views[i].camera.cam_from_world.translation, views[i].camera.cam_from_world.translation);
    for (std::size_t p = 0; p < views[i].polygons.size(); ++p) EXPECT_TRUE(back.views[i].polygons[p].points == views[i].polygons[p].points);
  }
  ExactHullSummary s1, s2;
  const TriangleMesh m1 = ComputeExactVisualHull(views, box, {}, &s1);
  const TriangleMesh m2 = ComputeExactVisualHull(back.views, back.box, {}, &s2);
  ASSERT_TRUE(s1.Ok()) << s1.message;
  EXPECT_TRUE(m1.vertices == m2.vertices);
  EXPECT_TRUE(m1.faces == m2.faces);
  EXPECT_THROW(ReadExactHullInput(tmp.path() / "missing.json"), Error);
}

// The per-face algorithm on input it cannot close (exact lattice polygons, point-symmetric
// stations: 6 open edges): without the fallback the status says not-closed, with it the mesh is
// the corefinement's and the status says so.
TEST(ViewingEdges, FacesFallbackIsReportedInTheStatus) {
  const Eigen::Vector3d c(0.01, -0.02, 0.06);
  auto cams = testing::Stations(c, 0.4, 1, 2, 100, 75, 125.0);
  cams.push_back(testing::MakeCamera(c - Eigen::Vector3d(0, 0, 0.4), c, 100, 75, 125.0, Eigen::Vector3d::UnitY()));
  std::vector<ViewPolygons> views;
  SilhouettePolygonOptions po{0.5, OutsideImagePolicy::kOutside, 0.0};
  po.perturb_px = 0.0;
  for (const Camera& cam : cams) views.push_back(PolygonsFromMask(cam, testing::SphereMask(cam, c, 0.05), po));
  const AxisBox box = AxisBox::AroundSphere(c, 0.075);
  ExactHullOptions o;
  o.algorithm = ExactHullAlgorithm::kFaces;
  ExactHullSummary plain, fallback, ve;
  ComputeExactVisualHull(views, box, o, &plain);
  ASSERT_EQ(plain.status, ExactHullStatus::kNotClosed) << "the input is meant to defeat the per-face algorithm";
  EXPECT_FALSE(plain.Ok());
  o.fallback_to_corefinement = true;
  const TriangleMesh m = ComputeExactVisualHull(views, box, o, &fallback);
  EXPECT_EQ(fallback.status, ExactHullStatus::kOkAfterFallback);
  EXPECT_EQ(ToString(fallback.status), "ok-fallback");
  EXPECT_NE(fallback.message.find("open edges"), std::string::npos) << fallback.message;
  EXPECT_TRUE(m.IsClosed());
  ComputeExactVisualHull(views, box, {}, &ve);
  ASSERT_EQ(ve.status, ExactHullStatus::kOk) << ve.message;
  EXPECT_NEAR(ve.volume, fallback.volume, 1e-9 * fallback.volume);
}

// Voxel vertices bisected onto the hull along their grid edges: the surface follows the hull
// (OnHullFraction: 1 px steps along the normals) where edge midpoints do not, at a coarse grid
// of an analytic sphere seen by 13 views.
TEST(VoxelCarving, BisectedVerticesLieOnTheHull) {
  const Eigen::Vector3d c(0.0, 0.0, 0.05);
  const auto cams = testing::Stations(c, 0.4, 4, 8, 160, 120, 200.0);
  std::vector<cv::Mat> masks;
  for (const Camera& cam : cams) masks.push_back(testing::SphereMask(cam, c, 0.05));
  const VisualHullTest hull(cams, masks);
  const AxisBox box = AxisBox::AroundSphere(c, 0.06);
  VoxelCarvingOptions o;
  o.resolution = 24;
  o.refine_steps = 0;
  const double midpoints = OnHullFraction(CarveVoxels(hull, box, o), hull, 5000);
  o.refine_steps = 10;
  VoxelCarvingSummary s;
  const TriangleMesh refined = CarveVoxels(hull, box, o, &s);
  const double bisected = OnHullFraction(refined, hull, 5000);
  EXPECT_TRUE(s.closed);
  EXPECT_GT(bisected, 0.95);
  EXPECT_LT(midpoints, bisected - 0.1);
  // Parallel carving gives the same mesh.
  o.num_threads = 2;
  const TriangleMesh parallel = CarveVoxels(hull, box, o);
  EXPECT_TRUE(parallel.vertices == refined.vertices);
  EXPECT_TRUE(parallel.faces == refined.faces);
}

}  // namespace
}  // namespace fvg
