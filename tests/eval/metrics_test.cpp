#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <random>

#include "../hull/synthetic_views.h"
#include "eval_inputs.h"
#include "fvg/core/error.h"
#include "fvg/eval/evaluation.h"
#include "fvg/eval/grasp_truth.h"
#include "fvg/eval/metrics.h"
#include "fvg/hull/exact_hull.h"
#include "fvg_test.h"
#include "headless_browser.h"
#include "fvg/io/mesh_io.h"

namespace fvg {
namespace {

TriangleMesh Cube(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  TriangleMesh m;
  for (int c = 0; c < 8; ++c)
    m.vertices.emplace_back((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z());
  const int q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : q) {
    m.faces.push_back({f[0], f[1], f[2]});
    m.faces.push_back({f[0], f[2], f[3]});
  }
  return m;
}

TEST(Metrics, ConcentricSpheresAreAtTheirRadiusDifference) {
  const double r = 1.0, d = 0.1;
  const TriangleMesh inner = Icosphere(r, 4), outer = Icosphere(r + d, 4);
  ASSERT_TRUE(inner.IsClosed());
  SurfaceComparisonOptions o;
  o.samples = 5000;
  o.iou_samples = 20000;
  const SurfaceComparison c = CompareMeshes(outer, inner, o);
  // Tessellation error of level 4 (chord sagitta) is below 1e-3 * r.
  EXPECT_NEAR(c.result_to_truth.mean, d, 2e-3);
  EXPECT_NEAR(c.result_to_truth.median, d, 2e-3);
  EXPECT_NEAR(c.truth_to_result.mean, d, 2e-3);
  EXPECT_NEAR(c.hausdorff, d, 3e-3);
  EXPECT_NEAR(c.chamfer, d, 2e-3);
  EXPECT_LT(c.normal_error_mean_deg, 2.0);
  ASSERT_TRUE(c.has_volume_iou);
  EXPECT_NEAR(c.volume_iou, std::pow(r / (r + d), 3), 0.02);
}

TEST(Metrics, ShiftedCubeIoUAndHausdorff) {
  const TriangleMesh a = Cube({0, 0, 0}, {1, 1, 1}), b = Cube({0.5, 0, 0}, {1.5, 1, 1});
  double se = 0;
  const double iou = VolumeIoU(a, b, 100000, 3, &se);
  EXPECT_NEAR(iou, 1.0 / 3.0, 0.01);
  EXPECT_GT(se, 0.0);
  SurfaceComparisonOptions o;
  o.samples = 20000;
  o.iou_samples = 20000;
  const SurfaceComparison c = CompareMeshes(b, a, o);
  EXPECT_NEAR(c.hausdorff, 0.5, 0.01);  // the far face of b is 0.5 from a
  EXPECT_NEAR(c.volume_iou, 1.0 / 3.0, 0.02);
}

TEST(Metrics, IdenticalAndFlippedNormals) {
  const TriangleMesh a = Icosphere(1.0, 3);
  TriangleMesh flipped = a;
  for (auto& f : flipped.faces) std::swap(f[1], f[2]);
  SurfaceComparisonOptions o;
  o.samples = 2000;
  o.iou_samples = 1000;
  EXPECT_LT(CompareMeshes(a, a, o).normal_error_mean_deg, 1e-6);
  EXPECT_NEAR(CompareMeshes(flipped, a, o).normal_error_mean_deg, 180.0, 1e-6);
  EXPECT_LT(CompareMeshes(a, a, o).hausdorff, 1e-12);
}

TEST(Metrics, OpenOrEmptyResultsAreHandled) {
  TriangleMesh open = Cube({0, 0, 0}, {1, 1, 1});
  open.faces.pop_back();
  SurfaceComparisonOptions o;
  o.samples = 500;
  const SurfaceComparison c = CompareMeshes(open, Cube({0, 0, 0}, {1, 1, 1}), o);
  EXPECT_FALSE(c.has_volume_iou);
  EXPECT_NE(c.message.find("not closed"), std::string::npos);
  EXPECT_THROW(CompareMeshes(TriangleMesh{}, open, o), Error);
  EXPECT_THROW(VolumeIoU(open, open, 100, 1), Error);
  const MeshDistance md(open);
  EXPECT_THROW(md.Inside(Eigen::Vector3d(0.5, 0.5, 0.5)), Error);
}

TEST(Metrics, PointsOnASphereAgainstItsMesh) {
  const TriangleMesh s = Icosphere(1.0, 4);
  std::vector<Eigen::Vector3d> pts, nrm;
  for (int i = 0; i < 2000; ++i) {
    const double z = -1.0 + 2.0 * (i + 0.5) / 2000, phi = i * 2.39996;
    const Eigen::Vector3d p(std::sqrt(1 - z * z) * std::cos(phi), std::sqrt(1 - z * z) * std::sin(phi), z);
    pts.push_back(1.05 * p);
    nrm.push_back(p);
  }
  SurfaceComparisonOptions o;
  o.samples = 2000;
  const SurfaceComparison c = ComparePoints(pts, nrm, s, o);
  EXPECT_NEAR(c.result_to_truth.mean, 0.05, 2e-3);
  EXPECT_LT(c.normal_error_mean_deg, 2.0);
  const DistanceStats d = PointsToMeshDistance(pts, s);
  EXPECT_NEAR(d.max, 0.05, 2e-3);
}

TEST(Metrics, RenderedMaskOfACubeMatchesTheRayCastMask) {
  const Eigen::Vector3d lo(-0.02, -0.02, 0.0), hi(0.02, 0.02, 0.04);
  const Camera cam = testing::MakeCamera({0.25, 0.2, 0.2}, {0, 0, 0.02}, 320, 240, 600.0);
  const cv::Mat a = RenderMeshMask(Cube(lo, hi), cam), b = testing::BoxMask(cam, lo, hi);
  EXPECT_GT(MaskIoU(a, b), 0.97);
  EXPECT_NEAR(MaskIoU(b, b), 1.0, 1e-12);
  EXPECT_NEAR(MaskIoU(cv::Mat(10, 10, CV_8UC1, cv::Scalar(0)), cv::Mat(10, 10, CV_8UC1, cv::Scalar(0))), 1.0, 1e-12);
}

TEST(Metrics, FastExactHullMatchesCorefinementInHausdorff) {
  const Eigen::Vector3d c(0.0, 0.0, 0.05);
  auto cams = testing::Stations(c, 0.4, 1, 2, 120, 90, 150.0);
  std::vector<ViewPolygons> views;
  SilhouettePolygonOptions po;
  po.outside_image = OutsideImagePolicy::kOutside;
  for (const auto& cam : cams) views.push_back(PolygonsFromMask(cam, testing::SphereMask(cam, c, 0.05), po));
  const AxisBox box = AxisBox::AroundSphere(c, 0.08);
  ExactHullSummary fs, ss;
  const TriangleMesh fast = ComputeExactVisualHullFaces(views, box, 1, &fs);
  const TriangleMesh slow = ComputeExactVisualHullCorefinement(views, box, true, &ss);
  ASSERT_TRUE(fs.Ok()) << fs.message;
  ASSERT_TRUE(ss.Ok()) << ss.message;
  SurfaceComparisonOptions o;
  o.samples = 5000;
  o.iou_samples = 2000;
  const SurfaceComparison cmp = CompareMeshes(fast, slow, o);
  // Both are the same polyhedron: every sample of one lies on the other to rounding.
  EXPECT_LT(cmp.result_to_truth.p95, 1e-7);
  EXPECT_LT(cmp.truth_to_result.p95, 1e-7);
  EXPECT_LT(cmp.hausdorff, 1e-7);
}

// fvg-eval's failure handling: error rows carry the status and message and no metric values.
TEST(Eval, ErrorRowsHaveStatusMessageAndNoMetrics) {
  EvalOptions o;
  o.methods = {"sphere", "voxel"};
  const auto rows = ErrorRows("broken_set", o, "cannot read masks/000.png");
  ASSERT_EQ(rows.size(), 2u);
  for (const auto& r : rows) {
    EXPECT_EQ(r.dataset, "broken_set");
    EXPECT_EQ(r.metrics.at("status"), "error");
    EXPECT_EQ(r.metrics.at("message"), "cannot read masks/000.png");
    EXPECT_TRUE(std::isnan(r.metrics.at("chamfer").get<double>()));
  }
  EXPECT_EQ(rows[1].method, "voxel");
  EXPECT_THROW(LoadEvalInputs("/nonexistent/fvg-dataset", o), Error);
}

// Two analytic sphere views: exact-hull above the edge limit is skipped with its reason while
// voxel carving still runs; methods that throw become error rows.
TEST(Eval, SkippedAndFailingMethodsGiveRowsAndTheRunGoesOn) {
  const Eigen::Vector3d c(0.0, 0.0, 0.05);
  EvalInputs in = SphereEvalInputs("two_views", testing::Stations(c, 0.4, 1, 0, 80, 60, 100.0), c, 0.05, false);
  EvalOptions o;
  o.methods = {"exact-hull", "voxel"};
  o.folds = 0;
  o.method_options["voxel-resolution"] = 16;
  o.method_options["exact-hull-max-edges"] = 5;
  const auto rows = EvaluateDataset(in, o);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].metrics.at("status"), "skipped");
  EXPECT_NE(rows[0].result.message.find("--exact-hull-max-edges"), std::string::npos);
  EXPECT_EQ(rows[1].metrics.at("status"), "ok") << rows[1].result.message;
  // A mask of the wrong size makes every method throw: one error row each, no exception.
  in.masks[0] = cv::Mat(10, 10, CV_8UC1, cv::Scalar(255));
  o.method_options["exact-hull-max-edges"] = 0;
  std::vector<MethodEvaluation> failing;
  ASSERT_NO_THROW(failing = EvaluateDataset(in, o));
  ASSERT_EQ(failing.size(), 2u);
  for (const auto& r : failing) {
    EXPECT_EQ(r.metrics.at("status"), "error");
    EXPECT_NE(r.result.message.find("10x10"), std::string::npos) << r.result.message;
  }
}

// The ground-truth mesh as the grasp scoring's true surface: closest points on a sphere's mesh lie
// on the sphere (to the faceting), with outward normals, also when the mesh is inside out.
TEST(GraspTruth, MeshTrueSurfaceOfASphere) {
  TriangleMesh mesh = Icosphere(0.05, 4, Eigen::Vector3d(0, 0, 0.05));
  for (int flipped = 0; flipped < 2; ++flipped) {
    const MeshTrueSurface truth(mesh, "icosphere");
    for (const Eigen::Vector3d& d : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0.3, -0.8, 0.5).normalized()}) {
      const TrueSurfacePoint q = truth.Closest(Eigen::Vector3d(0, 0, 0.05) + 0.06 * d);
      EXPECT_NEAR((q.point - Eigen::Vector3d(0, 0, 0.05)).norm(), 0.05, 2e-4);  // level 4: 0.2 mm facets
      EXPECT_GT(q.normal.dot(d), std::cos(3.0 * M_PI / 180.0)) << "flipped " << flipped;
    }
    for (auto& f : mesh.faces) std::swap(f[1], f[2]);
  }
}

// A wedge (a triangular prism along z) whose apex edge, on the z axis, is as sharp as a thin rim:
// cross-section A = (0, 0), B = (-40, 10), C = (-40, -10) mm, z in [-20, 20] mm. Its side faces'
// normals (0.243, +-0.970, 0) are 152 deg apart, so outside the apex the normal of one of them can
// point away from the query point.
TriangleMesh Wedge() {
  TriangleMesh m;
  const Eigen::Vector2d corners[3] = {{0.0, 0.0}, {-0.04, 0.01}, {-0.04, -0.01}};
  for (const double z : {-0.02, 0.02})
    for (const auto& c : corners) m.vertices.emplace_back(c.x(), c.y(), z);
  const std::vector<std::array<int, 3>> faces = {{0, 2, 1}, {3, 4, 5}, {0, 1, 4}, {0, 4, 3},
                                                 {1, 2, 5}, {1, 5, 4}, {2, 0, 3}, {2, 3, 5}};
  const Eigen::Vector3d inner(-0.027, 0.0, 0.0);
  for (auto f : faces) {  // outward by the centroid, independently of the listing
    const Eigen::Vector3d& a = m.vertices[f[0]];
    if ((m.vertices[f[1]] - a).cross(m.vertices[f[2]] - a).dot(a - inner) < 0.0) std::swap(f[1], f[2]);
    m.faces.push_back(f);
  }
  return m;
}

bool InsideWedge(const Eigen::Vector3d& p) {
  return std::abs(p.z()) < 0.02 && p.x() < 0.0 && p.x() > -0.04 && std::abs(p.y()) < -0.25 * p.x();
}

// The side of a query point comes from the closest feature's pseudo-normal: right all around the
// sharp apex, where one face's normal says "inside" for points outside.
TEST(GraspTruth, MeshTrueSurfaceSideAtASharpEdge) {
  const MeshTrueSurface truth(Wedge(), "wedge");
  for (int deg = -70; deg <= 70; deg += 10)
    for (const double d : {0.001, 0.01}) {
      const Eigen::Vector3d p(d * std::cos(deg * M_PI / 180.0), d * std::sin(deg * M_PI / 180.0), 0.003);
      const TrueSurfacePoint q = truth.Closest(p);
      EXPECT_LT((q.point - Eigen::Vector3d(0, 0, 0.003)).norm(), 1e-12) << deg;  // the apex edge
      EXPECT_EQ(q.side, 1) << deg << " deg, " << d << " m";
    }
  // Points inside and outside everywhere around it (faces, edges, corners) against the solid.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> x(-0.05, 0.01), yz(-0.03, 0.03);
  for (int i = 0; i < 4000; ++i) {
    const Eigen::Vector3d p(x(rng), yz(rng), yz(rng));
    const TrueSurfacePoint q = truth.Closest(p);
    if ((p - q.point).norm() < 1e-9) continue;
    EXPECT_EQ(q.side, InsideWedge(p) ? -1 : 1) << p.transpose();
  }
}

// A pad (r = 8 mm) closing along -x on the apex, its centre line 3 mm to the side: it touches the
// apex edge when x_c^2 + 3^2 = 8^2, a travel of 2 + 8 - sqrt(55) = 2.5838 mm beyond the planned
// contact (2, 3) mm, normal (sqrt(55), 3, 0) / 8 (22.0 deg off the planned one). The nearest
// point is the apex too, with a side face's normal, 76 deg off the planned normal.
TEST(GraspTruth, PadClosesOnASharpMeshEdge) {
  const MeshTrueSurface truth(Wedge(), "wedge");
  GroundTruthOptions options;
  options.pad_radius = {0.008};
  const Eigen::Vector3d contact(0.002, 0.003, 0.001);
  const GroundTruthContact c = CastPadOnTruth(contact, Eigen::Vector3d(1, 0, 0), 0.008, truth.Query(), options);
  ASSERT_EQ(c.cast, PadCast::kTouches);
  EXPECT_NEAR(c.signed_gap, 0.0025838015, 1e-6);
  EXPECT_LT((c.point - Eigen::Vector3d(0, 0, 0.001)).norm(), 1e-9);
  EXPECT_LT((c.normal - Eigen::Vector3d(std::sqrt(55.0), 3.0, 0.0) / 8.0).norm(), 1e-4);
  const TrueSurfacePoint nearest = truth.Closest(contact);
  EXPECT_NEAR(std::acos(nearest.normal.x()) * 180.0 / M_PI, 75.96, 0.01);
}

// fvg-eval plans a grasp on the sphere method's surface and scores it on the truth: on a sphere
// the hull of 13 views is within a millimetre or two of it, the grasp holds there.
TEST(GraspTruth, EvalScoresTheSphereMethodsGraspOnTheObject) {
  const Eigen::Vector3d c(0.0, 0.0, 0.05);
  const EvalInputs in = SphereEvalInputs("sphere_views", testing::Stations(c, 0.4, 4, 8, 160, 120, 200.0), c, 0.05, true);
  EvalOptions o;
  o.methods = {"sphere"};
  o.folds = 0;
  o.method_options["ns"] = 1500;
  const auto rows = EvaluateDataset(in, o);
  ASSERT_EQ(rows.size(), 1u);
  const Json& m = rows[0].metrics;
  EXPECT_EQ(m.at("grasp_status"), "converged") << m.dump();
  EXPECT_EQ(m.at("grasp_source"), "local");
  EXPECT_TRUE(m.at("grasp_force_closure").get<bool>());
  EXPECT_TRUE(m.at("grasp_gt_force_closure").get<bool>());
  EXPECT_LT(m.at("grasp_gt_max_gap_mm").get<double>(), 3.0);
  EXPECT_EQ(m.at("grasp_gt_on_air").get<int>(), 0);
}

TEST(Metrics, FScoreIsTheHandCountedHarmonicMean) {
  double precision = 0, recall = 0;
  // Result distances 0.5, 2, 4 mm; truth distances 1, 3 mm; tau 2.5 mm: P = 2/3, R = 1/2.
  EXPECT_NEAR(FScore({0.0005, 0.002, 0.004}, {0.001, 0.003}, 0.0025, &precision, &recall), 4.0 / 7.0, 1e-12);
  EXPECT_NEAR(precision, 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(recall, 0.5, 1e-12);
  EXPECT_EQ(FScore({0.01}, {0.01}, 0.001), 0.0);
  EXPECT_THROW(FScore({}, {0.01}, 0.001), Error);
  EXPECT_THROW(FScore({0.01}, {0.01}, 0.0), Error);
  EXPECT_EQ(FScoreKey(0.002), "fscore_2mm");
  EXPECT_EQ(FScoreKey(0.0005), "fscore_0.5mm");
}

// A result from another tool: an icosphere 1 mm larger than the truth, as a mesh file and as a
// point cloud file. Every result->truth distance is 1 mm and every truth->result one at most
// 1 mm + the points' spacing (~2 mm), so F = 1 at tau = 5 mm and 0 at 0.5 mm; seen from the 13
// views its silhouettes are discs (R / (R + 1 mm))^-2 larger than the masks': IoU ~ 0.96.
TEST(Eval, ExternalResultsAreScoredLikeMethods) {
  const Eigen::Vector3d c(0.0, 0.0, 0.05);
  const double radius = 0.05, offset = 0.001;
  const EvalInputs in = SphereEvalInputs("sphere", testing::Stations(c, 0.4, 6, 6, 320, 240, 400.0), c, radius, true);
  testing::TempDir tmp;
  const TriangleMesh bigger = Icosphere(radius + offset, 4, c);
  WriteMesh(tmp.path() / "other.ply", bigger);
  PointCloud cloud;
  cloud.points = bigger.vertices;
  WritePointCloudPly(tmp.path() / "other_points.ply", cloud);
  EvalOptions o;
  o.fscore_tau_m = {0.0005, 0.005};
  for (const char* file : {"other.ply", "other_points.ply"}) {
    const Reconstruction r = LoadExternalResult("other", tmp.path() / file);
    EXPECT_EQ(r.is_mesh, std::string(file) == "other.ply") << file;
    const MethodEvaluation ev = EvaluateResult(in, r, o);
    const Json& m = ev.metrics;
    EXPECT_EQ(m.at("method"), "other");
    EXPECT_EQ(m.at("source"), "external");
    EXPECT_NEAR(m.at("acc_mean").get<double>(), offset, 5e-5) << file;
    EXPECT_EQ(m.at("fscore_5mm").get<double>(), 1.0) << file;
    EXPECT_EQ(m.at("fscore_0.5mm").get<double>(), 0.0) << file;
    const double expected_iou = std::pow(radius / (radius + offset), 2);
    // Discs of about 50 px radius: one pixel of rasterisation at the rim is 0.04 of the IoU.
    // Points are drawn as discs of 0.75 x their spacing, which leaves gaps: only a lower bound.
    if (r.is_mesh) {
      EXPECT_NEAR(m.at("sil_iou_views_mean").get<double>(), expected_iou, 0.04);
      EXPECT_NEAR(m.at("volume_iou").get<double>(), std::pow(radius / (radius + offset), 3), 0.02);
    } else {
      EXPECT_GT(m.at("sil_iou_views_mean").get<double>(), 0.7);
    }
  }
  EXPECT_THROW(LoadExternalResult("missing", tmp.path() / "missing.ply"), Error);
}

// The sphere method's points meshed on their grid give it a volume IoU against the truth: on an
// analytic sphere (13 stations, exact masks) the mesh is closed and holds the sphere (every point
// lies on the visual hull, outside the sphere, and its chords dip in by far less than the hull
// bulges), so the IoU is the truth's volume over the mesh's.
TEST(Eval, SphereMethodMeshGivesVolumeIoU) {
  const Eigen::Vector3d c(0.0, 0.0, 0.05);
  const EvalInputs in = SphereEvalInputs("sphere_13", testing::Stations(c, 0.4, 6, 6, 320, 240, 400.0), c, 0.05, true);
  EvalOptions o;
  o.methods = {"sphere"};
  o.folds = 0;
  o.method_options["ns"] = 1500;
  const auto rows = EvaluateDataset(in, o);
  ASSERT_EQ(rows.size(), 1u);
  const Json& m = rows[0].metrics;
  ASSERT_EQ(m.at("status"), "ok") << rows[0].result.message;
  ASSERT_TRUE(m.at("closed").get<bool>());
  EXPECT_TRUE(rows[0].result.mesh.IsClosed());
  EXPECT_EQ(m.at("faces").get<std::size_t>(), rows[0].result.mesh.faces.size());
  const double mesh_volume = m.at("volume").get<double>();
  EXPECT_GT(mesh_volume, in.truth.SignedVolume());
  EXPECT_NEAR(m.at("volume_iou").get<double>(), in.truth.SignedVolume() / mesh_volume, 0.02);
  EXPECT_GT(m.at("volume_iou").get<double>(), 0.6);
}

// fvg-eval's report on two datasets (an analytic sphere and a box, 13 stations, exact masks,
// sphere method and voxel carving): every result kept as PLY, the per-vertex error PLY holding
// each point's distance to the truth (for the sphere: | |p - c| - R | up to the icosphere's
// 0.2 mm approximation), each figure as PNG + SVG + CSV, and the page in headless chromium
// with no console message or error, a dataset selector with both datasets and a drawn 3D view
// (not blank in the screenshot); then the box's report alone, drawn the same way.
TEST(EvalReport, TwoDatasetsWithKeptResultsErrorsFiguresAndA3DView) {
  const Eigen::Vector3d c(0.0, 0.0, 0.05);
  const double radius = 0.05;
  EvalInputs sphere = SphereEvalInputs("sphere", testing::Stations(c, 0.4, 6, 6, 320, 240, 400.0), c, radius, true);
  EvalInputs box;
  const Eigen::Vector3d lo(-0.03, -0.02, 0.0), hi(0.03, 0.02, 0.06);
  box.name = "box";
  box.cameras = sphere.cameras;
  for (const auto& cam : box.cameras) box.masks.push_back(testing::BoxMask(cam, lo, hi));
  box.center = (lo + hi) / 2;
  box.radius = 0.06;
  box.has_truth = true;
  box.truth = Cube(lo, hi);
  EvalOptions o;
  o.methods = {"sphere", "voxel"};
  o.folds = 0;
  o.method_options["ns"] = 1500;
  o.method_options["voxel-resolution"] = 48;
  std::vector<MethodEvaluation> rows = EvaluateDataset(sphere, o);
  for (auto& r : EvaluateDataset(box, o)) rows.push_back(std::move(r));
  ASSERT_EQ(rows.size(), 4u);
  for (const auto& r : rows) ASSERT_EQ(r.metrics.at("status"), "ok") << r.dataset << " " << r.method;
  testing::TempDir tmp;
  const std::filesystem::path out = tmp.path() / "eval";
  WriteEvaluationReport(out, {&sphere, &box}, rows, "fvg-eval (test)");

  for (const char* name : {"sphere_sphere.ply", "sphere_sphere_mesh.ply", "sphere_voxel.ply", "box_voxel.ply"})
    EXPECT_TRUE(std::filesystem::exists(out / "results" / name)) << name;
  EXPECT_TRUE(ReadMesh(out / "results/sphere_sphere_mesh.ply").IsClosed());
  const PointCloud errors = ReadPointCloudPly(out / "results/sphere_sphere_error.ply");
  ASSERT_TRUE(errors.double_properties.count("error"));
  ASSERT_EQ(errors.double_properties.at("error").size(), errors.size());
  ASSERT_GT(errors.size(), 1000u);
  for (std::size_t i = 0; i < errors.size(); ++i)
    EXPECT_NEAR(errors.double_properties.at("error")[i], std::abs((errors.points[i] - c).norm() - radius), 2e-4);
  for (const char* stem : {"cdf_sphere", "hist_sphere", "cdf_box", "chamfer_vs_time"})
    for (const char* ext : {".png", ".svg", ".csv"})
      EXPECT_TRUE(std::filesystem::exists(out / "figures" / (std::string(stem) + ext))) << stem << ext;

  const std::filesystem::path chromium = testing::ChromiumPath();
  if (chromium.empty()) GTEST_SKIP() << "chromium not found (Debian package chromium, or set FVG_CHROMIUM)";
  // The view follows the metrics table and the figures: a window tall enough to hold it.
  const int window_height = 7000;
  const testing::BrowserPage page = testing::OpenInHeadlessChromium(chromium, out / "report.html", tmp.path() / "browser",
                                                                    1200, window_height);
  const auto view = testing::CheckReportPage(page, "fvg-viewer-0");
  ASSERT_FALSE(view.empty());
  // The first scene opens with the truth and the sphere method's mesh: at least both their faces.
  EXPECT_GE(std::stoul(view.at("data-triangles")),
            sphere.truth.faces.size() + rows[0].result.mesh.faces.size());
  EXPECT_NE(page.dom.find(">sphere</option>"), std::string::npos);
  EXPECT_NE(page.dom.find(">box</option>"), std::string::npos);

  // The box's own report (one dataset, no selector): its view draws the box's truth and results.
  const std::filesystem::path box_out = tmp.path() / "eval_box";
  const std::vector<MethodEvaluation> box_rows(rows.begin() + 2, rows.end());
  ASSERT_EQ(box_rows.front().dataset, "box");
  WriteEvaluationReport(box_out, {&box}, box_rows, "fvg-eval (test, box)");
  const testing::BrowserPage box_page =
      testing::OpenInHeadlessChromium(chromium, box_out / "report.html", tmp.path() / "browser_box", 1200,
                                      window_height);
  const auto box_view = testing::CheckReportPage(box_page, "fvg-viewer-0");
  ASSERT_FALSE(box_view.empty());
  EXPECT_GE(std::stoul(box_view.at("data-triangles")), box.truth.faces.size() + box_rows[0].result.mesh.faces.size());
  EXPECT_EQ(box_page.dom.find(">sphere</option>"), std::string::npos);
}

}  // namespace
}  // namespace fvg
