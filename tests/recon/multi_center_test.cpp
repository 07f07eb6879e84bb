// Sphere compression from several centres on analytic shapes that are not star-shaped: a U, two
// boxes joined by a thin bar, a torus with the main centre in its tube. Truth is analytic: a point
// is in the visual hull when the ray from every camera through it meets the shape (ray-box and
// ray-torus tests, independent of the masks and of the code under test).
#include "fvg/recon/multi_center.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>

#include "analytic_scene.h"
#include "coarse_carve.h"
#include "fvg/recon/center.h"
#include "fvg/recon/sphere_grid.h"
#include "fvg/recon/surface_io.h"
#include "fvg_test.h"
#include "scene_fixture.h"

namespace fvg {
namespace {

using testing::AnalyticScene;
using testing::MakeScene;
using testing::RayHit;

struct Box {
  Eigen::Vector3d lo, hi;
};

// Union of axis-aligned boxes: slab test per box.
RayHit BoxesHit(std::vector<Box> boxes) {
  return [boxes](const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
    for (const Box& b : boxes) {
      double t0 = 0.0, t1 = 1e9;
      bool miss = false;
      for (int k = 0; k < 3 && !miss; ++k) {
        if (std::abs(d[k]) < 1e-15) {
          if (o[k] < b.lo[k] || o[k] > b.hi[k]) miss = true;
          continue;
        }
        double a = (b.lo[k] - o[k]) / d[k], c = (b.hi[k] - o[k]) / d[k];
        if (a > c) std::swap(a, c);
        t0 = std::max(t0, a);
        t1 = std::min(t1, c);
        if (t0 > t1) miss = true;
      }
      if (!miss) return true;
    }
    return false;
  };
}

// The analytic visual hull: every camera's ray through the point meets the shape.
bool InHull(const RayHit& hit, const std::vector<Camera>& cams, const Eigen::Vector3d& p) {
  for (const Camera& c : cams)
    if (!hit(c.Center(), (p - c.Center()).normalized())) return false;
  return true;
}

// The largest over the views of the image speed of p moving along u (pixels per metre).
double PixelsPerMetre(const std::vector<Camera>& cams, const Eigen::Vector3d& p, const Eigen::Vector3d& u) {
  double best = 0;
  const double s = 1e-6;
  for (const Camera& c : cams) {
    const auto a = c.ProjectWorld(p), b = c.ProjectWorld(p + s * u);
    if (a && b) best = std::max(best, (*b - *a).norm() / s);
  }
  return best;
}

struct CoverageResult {
  MultiCenterSummary summary;
  std::shared_ptr<const SurfaceSnapshot> surface;
};

// Runs the compression from `center` and checks every point of the merged surface against the
// analytic hull: within `tolerance_px` of a crossing of its own ray from its own centre.
CoverageResult RunAndCheck(const AnalyticScene& scene, const RayHit& hit, const Eigen::Vector3d& center,
                           double tolerance_px, int n = 12, int max_centers = 8) {
  SphereCompressionOptions o;
  o.grid_resolution = n;
  o.tolerance_px = 0.25;
  const double radius = scene.sphere.radius + (center - scene.sphere.center).norm();
  CoverageOptions coverage;
  coverage.max_centers = max_centers;
  MultiCenterCompression compression(scene.hull, center, radius, o, coverage);
  int snapshots = 0;
  CoverageResult r;
  r.summary = compression.Run([&](std::shared_ptr<const SurfaceSnapshot> s) {
    ++snapshots;
    EXPECT_EQ(s->topology->size(), s->positions.size());
    EXPECT_EQ(static_cast<std::size_t>(s->topology->grid_count), s->centers.size());
  });
  r.surface = compression.Snapshot();
  EXPECT_EQ(r.summary.termination, CompressionTermination::kAllFixedOrLost) << r.summary.message;
  EXPECT_TRUE(r.surface->final);
  const auto& s = *r.surface;
  const std::size_t per_grid = static_cast<std::size_t>(6) * n * n;
  EXPECT_EQ(s.positions.size(), per_grid * r.summary.centers.size());
  std::size_t fixed = 0, off = 0;
  for (std::size_t i = 0; i < s.positions.size(); ++i) {
    if (s.states[i] != PointState::kFixed) continue;
    ++fixed;
    const Eigen::Vector3d& c = s.centers[i / per_grid];
    const Eigen::Vector3d u = (s.positions[i] - c).normalized();
    // The nearest change of the analytic hull's membership along the ray (sampled every 0.05
    // px-equivalents), and the view whose cone changes there: the point lies within the
    // tolerance of it in that view's image (a grazing cone moves the crossing far along the ray
    // for a small outline error, so px-equivalents alone would not do).
    const double px = 1.0 / PixelsPerMetre(scene.cameras, s.positions[i], u);
    double found = 1e9;
    Eigen::Vector3d before = s.positions[i], after = s.positions[i];
    for (double k = 0; k <= 8 && found > 1e8; k += 0.05)
      for (double sign : {-1.0, 1.0}) {
        const Eigen::Vector3d a = s.positions[i] + sign * k * px * u, b = s.positions[i] + sign * (k + 0.05) * px * u;
        if (found > 1e8 && InHull(hit, scene.cameras, a) != InHull(hit, scene.cameras, b)) {
          found = k;
          before = a;
          after = b;
        }
      }
    double image_distance = 1e9;
    for (const Camera& cam : scene.cameras) {
      const Eigen::Vector3d C = cam.Center();
      if (hit(C, (before - C).normalized()) == hit(C, (after - C).normalized())) continue;
      const auto p0 = cam.ProjectWorld(s.positions[i]), p1 = cam.ProjectWorld(after);
      if (p0 && p1) image_distance = std::min(image_distance, (*p1 - *p0).norm());
    }
    if (image_distance > tolerance_px) ++off;
  }
  EXPECT_EQ(fixed, r.summary.points_fixed);
  EXPECT_EQ(off, 0u) << off << " of " << fixed << " surface points not within " << tolerance_px
                     << " px of the analytic hull's boundary";
  std::size_t per_centre = 0;
  for (const auto& c : r.summary.centers) per_centre += c.surface;
  EXPECT_EQ(per_centre, r.summary.points_fixed);
  // Rings of the final topology: fixed neighbours are near (seams are stitched, not torn).
  const double spacing = 0.5 * M_PI / n;
  for (std::size_t i = 0; i < s.positions.size(); ++i) {
    if (s.states[i] != PointState::kFixed) continue;
    const double reach = 4.0 * spacing * (s.positions[i] - s.centers[i / per_grid]).norm();
    for (int j : s.topology->neighbors[i])
      if (j >= 0 && s.states[j] == PointState::kFixed && j / per_grid != i / per_grid) {
        EXPECT_LT((s.positions[j] - s.positions[i]).norm(), reach) << "stitched neighbour of " << i;
      }
  }
  std::cout << r.summary.message << "\n";
  return r;
}

// Fraction of `samples` (points on the hull's boundary) that have a surface point within one
// grid spacing of the main centre's grid at their distance from it (the resolution a single
// centre would give, where it saw them).
double Covered(const SurfaceSnapshot& s, const std::vector<Eigen::Vector3d>& samples) {
  std::size_t covered = 0;
  const double angular_spacing = 0.5 * M_PI / s.topology->grid_resolution;
  for (const auto& q : samples) {
    const double d = angular_spacing * (q - s.center).norm();
    double nearest = 1e9;
    for (std::size_t i = 0; i < s.positions.size(); ++i)
      if (s.states[i] == PointState::kFixed) nearest = std::min(nearest, (s.positions[i] - q).norm());
    covered += nearest < d;
  }
  return static_cast<double>(covered) / samples.size();
}

// Points on a rectangle {x = const} of a box's face, inset by 15 %.
std::vector<Eigen::Vector3d> FaceSamples(const Box& b, int axis, bool high) {
  std::vector<Eigen::Vector3d> out;
  const int u = (axis + 1) % 3, v = (axis + 2) % 3;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) {
      Eigen::Vector3d p;
      p[axis] = high ? b.hi[axis] : b.lo[axis];
      p[u] = b.lo[u] + (0.15 + 0.7 * i / 4.0) * (b.hi[u] - b.lo[u]);
      p[v] = b.lo[v] + (0.15 + 0.7 * j / 4.0) * (b.hi[v] - b.lo[v]);
      out.push_back(p);
    }
  return out;
}

Eigen::Vector3d DeepestCenter(const AnalyticScene& scene) {
  const Eigen::Vector3d r = Eigen::Vector3d::Constant(scene.sphere.radius);
  const DeepestPoint d = FindDeepestPoint(*scene.hull, scene.sphere.center - r, scene.sphere.center + r);
  EXPECT_TRUE(d.found) << d.message;
  return d.point;
}

TEST(MultiCenter, UShape) {
  const Box bar{{-0.06, -0.015, 0.0}, {0.06, 0.015, 0.03}};
  const Box left{{-0.06, -0.015, 0.0}, {-0.03, 0.015, 0.1}}, right{{0.03, -0.015, 0.0}, {0.06, 0.015, 0.1}};
  const RayHit hit = BoxesHit({bar, left, right});
  const AnalyticScene scene = MakeScene(hit, Eigen::Vector3d(0, 0, 0.05), 320, 240, 400, 0.5, true);
  const Eigen::Vector3d c = DeepestCenter(scene);
  EXPECT_TRUE(InHull(hit, scene.cameras, c));
  // Box silhouettes have sharp corners, which the sub-pixel outline of the masks rounds by up to
  // a pixel: 0.25 px tolerance + 1 px.
  const CoverageResult r = RunAndCheck(scene, hit, c, 1.25);
  const CoverageResult single = RunAndCheck(scene, hit, c, 1.25, 12, 1);
  EXPECT_GE(r.summary.centers.size(), 2u);
  // Hidden from the main centre and lost without the others; covered by them.
  EXPECT_GT(single.summary.lost_fraction, 0.015);
  EXPECT_LE(r.summary.lost_fraction, 0.005);
  EXPECT_EQ(r.summary.lost_never_entered, 0u);  // the centre is inside
  // The arms' outer faces and tops are on the merged surface.
  std::vector<Eigen::Vector3d> samples = FaceSamples(left, 0, false);
  for (const auto& p : FaceSamples(right, 0, true)) samples.push_back(p);
  for (const auto& p : FaceSamples(left, 2, true)) samples.push_back(p);
  for (const auto& p : FaceSamples(right, 2, true)) samples.push_back(p);
  EXPECT_GE(Covered(*r.surface, samples), 0.95);
  EXPECT_LT(Covered(*single.surface, samples), 0.9);  // one centre does not see them
}

// Two boxes joined by a thin bar: no single centre sees all of its hull.
const Box kLeftBox{{-0.07, -0.02, 0.03}, {-0.03, 0.02, 0.07}}, kRightBox{{0.03, -0.02, 0.03}, {0.07, 0.02, 0.07}};
const Box kBar{{-0.03, -0.004, 0.046}, {0.03, 0.004, 0.054}};
RayHit TwoBoxesJoinedByABar() { return BoxesHit({kLeftBox, kRightBox, kBar}); }

// Its multi-centre surface from the deepest centre (240 x 180 views) at grid resolution n.
auto TwoBoxesSurface(int n) {
  const AnalyticScene scene = MakeScene(TwoBoxesJoinedByABar(), Eigen::Vector3d(0, 0, 0.05), 240, 180, 300);
  SphereCompressionOptions o;
  o.grid_resolution = n;
  const Eigen::Vector3d c = DeepestCenter(scene);
  return CompressSphereCovered(scene.hull, c, scene.sphere.radius + (c - scene.sphere.center).norm(), o, {});
}

TEST(MultiCenter, TwoBoxesJoinedByAThinBar) {
  const RayHit hit = TwoBoxesJoinedByABar();
  const AnalyticScene scene = MakeScene(hit, Eigen::Vector3d(0, 0, 0.05), 320, 240, 400, 0.5, true);
  const Eigen::Vector3d c = DeepestCenter(scene);
  EXPECT_TRUE(InHull(hit, scene.cameras, c));
  const CoverageResult r = RunAndCheck(scene, hit, c, 1.25);  // sharp corners, as for the U
  const CoverageResult single = RunAndCheck(scene, hit, c, 1.25, 12, 1);
  EXPECT_GE(r.summary.centers.size(), 2u);
  EXPECT_GT(single.summary.lost_fraction, 0.015);
  EXPECT_LE(r.summary.lost_fraction, 0.005);
  // Both boxes' outer faces and tops.
  std::vector<Eigen::Vector3d> samples = FaceSamples(kLeftBox, 0, false);
  for (const auto& p : FaceSamples(kRightBox, 0, true)) samples.push_back(p);
  for (const auto& p : FaceSamples(kLeftBox, 2, true)) samples.push_back(p);
  for (const auto& p : FaceSamples(kRightBox, 2, true)) samples.push_back(p);
  EXPECT_GE(Covered(*r.surface, samples), 0.95);
  EXPECT_LT(Covered(*single.surface, samples), 0.9);  // one centre does not see them
}

TEST(MultiCenter, TorusWithTheCentreInItsTube) {
  const testing::Torus torus{Eigen::Vector3d(0, 0, 0.05), 0.04, 0.015};
  const RayHit hit = torus.AsHit();
  const AnalyticScene scene = MakeScene(hit, Eigen::Vector3d(0, 0, 0.05), 320, 240, 400, 0.5, true);
  const Eigen::Vector3d c(0.04, 0, 0.05);  // in the tube
  EXPECT_TRUE(InHull(hit, scene.cameras, c));
  const CoverageResult r = RunAndCheck(scene, hit, c, 0.6, 10);
  const CoverageResult single = RunAndCheck(scene, hit, c, 0.6, 10, 1);
  EXPECT_GE(r.summary.centers.size(), 2u);
  EXPECT_GT(single.summary.lost_fraction, 0.03);
  EXPECT_LE(r.summary.lost_fraction, 0.005);
  // The outer equator all round.
  std::vector<Eigen::Vector3d> samples;
  for (int k = 0; k < 24; ++k) {
    const double a = 2 * M_PI * k / 24;
    samples.emplace_back(0.055 * std::cos(a), 0.055 * std::sin(a), 0.05);
  }
  EXPECT_GE(Covered(*r.surface, samples), 0.95);
  EXPECT_LT(Covered(*single.surface, samples), 0.9);
}

TEST(MultiCenter, StarShapedHullIsThePlainCompression) {
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 0.5).normalized()).toRotationMatrix();
  const testing::Ellipsoid e(Eigen::Vector3d(0, 0.005, 0.045), rot * Eigen::Vector3d(0.06, 0.04, 0.03).asDiagonal());
  const AnalyticScene scene = MakeScene(e.AsHit(), Eigen::Vector3d(0, 0, 0.05), 320, 240, 400, 0.5, true);
  SphereCompressionOptions o;
  o.grid_resolution = 10;
  SphereCompression plain(scene.hull, scene.center, scene.sphere.radius, o);
  plain.Run();
  MultiCenterSummary summary;
  const auto merged = CompressSphereCovered(scene.hull, scene.center, scene.sphere.radius, o, {}, &summary);
  ASSERT_EQ(summary.centers.size(), 1u);
  EXPECT_EQ(summary.points_lost, 0u);
  EXPECT_EQ(summary.points_fixed, plain.Summary().points_fixed);
  for (std::size_t i = 0; i < merged->positions.size(); ++i) {
    EXPECT_EQ(merged->states[i], plain.States()[i]);
    EXPECT_EQ(merged->positions[i], plain.Positions()[i]);
  }
}

TEST(MultiCenter, MergedSurfaceRoundTripsThroughPly) {
  const auto surface = TwoBoxesSurface(8);
  ASSERT_GE(surface->topology->grid_count, 2);
  testing::TempDir tmp;
  WriteSurfacePly(tmp.path() / "surface.ply", *surface);
  const auto back = ReadSurfacePly(tmp.path() / "surface.ply");
  ASSERT_EQ(back->positions.size(), surface->positions.size());
  EXPECT_EQ(back->topology->grid_count, surface->topology->grid_count);
  for (std::size_t i = 0; i < back->positions.size(); ++i) {
    EXPECT_EQ(back->states[i] == PointState::kFixed, surface->states[i] == PointState::kFixed);
    if (surface->states[i] == PointState::kFixed) { EXPECT_LT((back->positions[i] - surface->positions[i]).norm(), 1e-6); }
    EXPECT_EQ(back->topology->neighbors[i], surface->topology->neighbors[i]) << i;  // the same stitched rings
  }
  for (std::size_t b2 = 0; b2 < surface->centers.size(); ++b2)
    EXPECT_LT((back->centers[b2] - surface->centers[b2]).norm(), 1e-9);
}

// The merged surface of several centres as a triangle mesh: one vertex per surface point, each
// face inside one centre's grid block and between grid neighbours there (its edges no longer than
// a few grid spacings at its distance from that centre), every block with surface points meshed,
// and the seams between blocks left open.
TEST(MultiCenter, MergedSurfaceMeshesEachCentresPatchOnItsGrid) {
  const auto surface = TwoBoxesSurface(12);
  ASSERT_GE(surface->topology->grid_count, 2);
  const std::size_t per_grid = 6u * 12u * 12u;
  ASSERT_EQ(surface->positions.size(), per_grid * surface->topology->grid_count);
  SurfaceMeshSummary summary;
  std::vector<int> grid_index;
  const TriangleMesh mesh = SnapshotToMesh(*surface, &summary, &grid_index);
  std::size_t fixed = 0;
  std::vector<std::size_t> fixed_in_block(surface->topology->grid_count, 0), faces_in_block(fixed_in_block);
  for (std::size_t i = 0; i < surface->states.size(); ++i)
    if (surface->states[i] == PointState::kFixed) ++fixed, ++fixed_in_block[i / per_grid];
  ASSERT_EQ(mesh.vertices.size(), fixed);
  ASSERT_EQ(grid_index.size(), fixed);
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
    EXPECT_EQ(mesh.vertices[v], surface->positions[grid_index[v]]);
  const double spacing = 0.5 * M_PI / 12;
  for (const auto& f : mesh.faces) {
    const std::size_t block = grid_index[f[0]] / per_grid;
    ++faces_in_block[block];
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(grid_index[f[k]] / per_grid, block) << "a face across two centres' grids";
      const Eigen::Vector3d& p = mesh.vertices[f[k]];
      const double reach = 4.0 * spacing * (p - surface->centers[block]).norm();
      EXPECT_LT((mesh.vertices[f[(k + 1) % 3]] - p).norm(), reach);
    }
  }
  for (std::size_t block = 0; block < fixed_in_block.size(); ++block)
    if (fixed_in_block[block] >= 3) { EXPECT_GT(faces_in_block[block], 0u) << "block " << block; }
  EXPECT_FALSE(summary.closed);
  EXPECT_GE(summary.holes, 1u);
  EXPECT_EQ(summary.points_not_fixed, surface->positions.size() - fixed);
}

TEST(MultiCenter, TheCentroidRayCentreInTheGapIsCoveredFromInside) {
  // The U's centroid rays meet in its gap, outside the hull: the main grid sees nothing from
  // there, and the further centres (placed inside the arms and bar) give the surface.
  const Box bar{{-0.06, -0.015, 0.0}, {0.06, 0.015, 0.03}};
  const Box left{{-0.06, -0.015, 0.0}, {-0.03, 0.015, 0.1}}, right{{0.03, -0.015, 0.0}, {0.06, 0.015, 0.1}};
  const RayHit hit = BoxesHit({bar, left, right});
  const AnalyticScene scene = MakeScene(hit, Eigen::Vector3d(0, 0, 0.05), 320, 240, 400, 0.5, true);
  const Eigen::Vector3d gap(0, 0, 0.07);
  ASSERT_FALSE(InHull(hit, scene.cameras, gap));
  const CoverageResult r = RunAndCheck(scene, hit, gap, 1.25);
  EXPECT_EQ(r.summary.centers[0].surface, 0u);  // nothing is seen from outside the hull
  EXPECT_GE(r.summary.centers.size(), 2u);
  EXPECT_GT(r.summary.points_fixed, 0u);
}

// Scenes that are not star-shaped around their centre: the U (on a table: its bottom face lies
// on the support plane, and the bounding ball is the verified sphere), the two boxes joined by a
// thin bar, the torus with the centre in its tube.
struct NonStarScene {
  std::string name;
  AnalyticScene scene;
  Eigen::Vector3d center;
};

std::vector<NonStarScene> MakeNonStarScenes() {
  std::vector<NonStarScene> out;
  const Box bar{{-0.06, -0.015, 0.0}, {0.06, 0.015, 0.03}};
  const Box left{{-0.06, -0.015, 0.0}, {-0.03, 0.015, 0.1}}, right{{0.03, -0.015, 0.0}, {0.06, 0.015, 0.1}};
  AnalyticScene u = MakeScene(BoxesHit({bar, left, right}), Eigen::Vector3d(0, 0, 0.05), 320, 240, 400, 0.5, true);
  VisualHullTestOptions bounded;
  bounded.mask_is_coverage = true;
  bounded.support_plane = Eigen::Vector4d(0, 0, 1, 0);
  bounded.bounding_ball = VisualHullTestOptions::Ball{u.sphere.center, u.sphere.radius};
  u.hull = std::make_shared<VisualHullTest>(u.cameras, u.masks, bounded);
  const Eigen::Vector3d u_center = DeepestCenter(u);
  out.push_back({"U on a table", std::move(u), u_center});
  AnalyticScene boxes = MakeScene(TwoBoxesJoinedByABar(), Eigen::Vector3d(0, 0, 0.05), 320, 240, 400, 0.5, true);
  const Eigen::Vector3d boxes_center = DeepestCenter(boxes);
  out.push_back({"two boxes and a bar", std::move(boxes), boxes_center});
  const testing::Torus torus{Eigen::Vector3d(0, 0, 0.05), 0.04, 0.015};
  out.push_back({"torus", MakeScene(torus.AsHit(), Eigen::Vector3d(0, 0, 0.05), 320, 240, 400, 0.5, true),
                 Eigen::Vector3d(0.04, 0, 0.05)});
  return out;
}
const std::vector<NonStarScene>& NonStarScenes() {
  static const std::vector<NonStarScene> scenes = MakeNonStarScenes();
  return scenes;
}

// The star certificate against the hull test itself: a certified segment has every one of 400
// evenly spaced points inside (Contains); certified and uncertified segments both occur, and so
// do segments that leave the hull (none of them certified). The march with the certificate
// returns exactly what the full march returns, with fewer projections.
TEST(MultiCenter, StarCertificatesCertifyOnlySegmentsInsideTheHull) {
  for (const NonStarScene& t : NonStarScenes()) {
    SCOPED_TRACE(t.name);
    const VisualHullTest& hull = *t.scene.hull;
    ASSERT_TRUE(hull.Contains(t.center));
    const recon_detail::StarCertificate certificate = recon_detail::MakeStarCertificate(hull, t.center);
    EXPECT_EQ(certificate.ValidViews(), t.scene.cameras.size());
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    int inside = 0, certified = 0, leaving = 0, ended_early = 0, finite_runs = 0;
    std::uint64_t reads_full = 0, reads_certified = 0;
    for (int trial = 0; trial < 40000 && inside < 400; ++trial) {
      const Eigen::Vector3d x = t.scene.sphere.center + t.scene.sphere.radius * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
      const bool is_certified = recon_detail::SegmentCertified(hull, certificate, x);
      const bool x_inside = hull.Contains(x);
      if (!is_certified && !x_inside) continue;
      bool all_inside = true;
      for (int k = 0; k <= 400 && all_inside; ++k) all_inside = hull.Contains(x + (k / 400.0) * (t.center - x));
      if (is_certified) {
        ++certified;
        EXPECT_TRUE(all_inside) << "certified segment from " << x.transpose() << " leaves the hull";
      }
      if (!x_inside) continue;
      ++inside;
      leaving += !all_inside;
      std::uint64_t full = 0, fast = 0;
      const double run_full = recon_detail::InsideRun(hull, x, t.center, 1.0, &full);
      const double run_fast = recon_detail::InsideRun(hull, x, t.center, 1.0, &fast, &certificate);
      EXPECT_EQ(run_full, run_fast) << "from " << x.transpose();
      // A finite run is the distance of a probe the march found outside the hull; a segment that
      // the march takes as inside has every one of the dense points inside, where the dense
      // march finds no outside stretch (of any of its 401 points) longer than one of its steps.
      const Eigen::Vector3d toward = (t.center - x).normalized();
      if (std::isfinite(run_full)) {
        EXPECT_FALSE(hull.Contains(x + run_full * toward)) << "from " << x.transpose();
        ++finite_runs;
      } else {
        int outside_in_a_row = 0, longest = 0;
        for (int k = 0; k <= 400; ++k) {
          outside_in_a_row = hull.Contains(x + (k / 400.0) * (t.center - x)) ? 0 : outside_in_a_row + 1;
          longest = std::max(longest, outside_in_a_row);
        }
        EXPECT_LE(longest, 1) << "from " << x.transpose();
      }
      EXPECT_LE(fast, full);
      ended_early += fast < full;
      reads_full += full;
      reads_certified += fast;
    }
    std::cout << t.name << ": " << inside << " inside points, " << certified << " certified, " << leaving
              << " segments leave the hull, " << ended_early << " marches ended early, projections "
              << reads_full << " -> " << reads_certified << "\n";
    EXPECT_GE(inside, 300);
    EXPECT_GE(certified, inside / 10);
    EXPECT_GE(leaving, 20);
    EXPECT_GE(finite_runs, leaving * 9 / 10);
    EXPECT_GE(ended_early, inside / 4);
    EXPECT_LT(reads_certified, reads_full * 3 / 4);
  }
}

// The view-by-view segment test (the centre placement's) against the hull test itself: a
// segment it takes as inside has every one of 4001 evenly spaced points inside (Contains), and
// one it rejects has a point outside (found among 4001, else among 400001 points). The 3D march
// steps over some of those outside stretches (thinner than its probes); the view-by-view test
// reads fewer cells than the march projects. Also with views that see only part of the
// segments (a close-up torus whose images clip it) and, for nearest-pixel classes, where it is
// the 3D march.
// A torus seen close up: every one of the 13 images cuts it off (no verified sphere: the torus's
// own box), the centre in its tube.
NonStarScene CloseUpTorusScene() {
  const testing::Torus torus{Eigen::Vector3d(0, 0, 0.05), 0.04, 0.015};
  AnalyticScene close;
  close.cameras = testing::PaperStations(Eigen::Vector3d(0, 0, 0.05), 0.5, 200, 150, 900);
  for (const Camera& c : close.cameras) close.masks.push_back(testing::RasteriseCoverage(c, torus.AsHit()));
  VisualHullTestOptions o;
  o.mask_is_coverage = true;
  close.hull = std::make_shared<VisualHullTest>(close.cameras, close.masks, o);
  close.sphere.center = Eigen::Vector3d(0, 0, 0.05);
  close.sphere.radius = 0.06;
  return {"close-up torus", std::move(close), Eigen::Vector3d(0.04, 0, 0.05)};
}

// The non-star scenes and the close-up torus, built once for the tests that use them all.
const std::vector<NonStarScene>& NonStarScenesAndCloseUpTorus() {
  static const std::vector<NonStarScene> scenes = [] {
    std::vector<NonStarScene> all = MakeNonStarScenes();
    all.push_back(CloseUpTorusScene());
    return all;
  }();
  return scenes;
}

TEST(MultiCenter, SegmentsTestedViewByViewAreInsideExactlyWhenEveryPointIs) {
  for (const NonStarScene& t : NonStarScenesAndCloseUpTorus()) {
    SCOPED_TRACE(t.name);
    const VisualHullTest& hull = *t.scene.hull;
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    std::vector<Eigen::Vector3d> points;
    for (int trial = 0; trial < 100000 && points.size() < 601; ++trial) {
      const Eigen::Vector3d x = t.scene.sphere.center + t.scene.sphere.radius * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
      if (hull.Contains(x)) points.push_back(x);
    }
    ASSERT_EQ(points.size(), 601u);
    auto first_outside = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, int n) {
      for (int k = 0; k <= n; ++k)
        if (!hull.Contains(a + (static_cast<double>(k) / n) * (b - a))) return k;
      return -1;
    };
    int inside = 0, rejected = 0, march_steps_over = 0;
    std::uint64_t reads_views = 0, reads_march = 0;
    int first_view = 0;
    for (std::size_t i = 0; i + 1 < points.size(); ++i) {
      const Eigen::Vector3d &a = points[i], &b = points[i + 1];
      const bool by_views = recon_detail::SegmentInsideHullByViews(hull, a, b, 1.0, &reads_views, &first_view);
      const bool by_march = recon_detail::SegmentInsideHull(hull, a, b, 1.0, &reads_march);
      const bool dense_inside = first_outside(a, b, 4000) < 0;
      if (by_views) {
        ++inside;
        EXPECT_TRUE(dense_inside) << "from " << a.transpose() << " to " << b.transpose();
      } else {
        ++rejected;
        if (dense_inside) { EXPECT_GE(first_outside(a, b, 400000), 0) << "from " << a.transpose() << " to " << b.transpose(); }
      }
      march_steps_over += by_march && !by_views;
      EXPECT_FALSE(by_views && !by_march) << "from " << a.transpose() << " to " << b.transpose();
    }
    std::cout << t.name << ": " << inside << " segments inside, " << rejected << " leave the hull, " << march_steps_over
              << " of them taken as inside by the 3D march; field reads " << reads_march << " (march) -> "
              << reads_views << " (view by view)\n";
    EXPECT_GE(inside, 50);
    EXPECT_GE(rejected, 50);
    EXPECT_LT(reads_views, reads_march / 2);
  }
  // Nearest-pixel classes: the 3D march's answers.
  const NonStarScene& u = NonStarScenes().front();
  VisualHullTestOptions pixel;
  pixel.boundary = SilhouetteBoundary::kPixel;
  const VisualHullTest hull(u.scene.cameras, u.scene.masks, pixel);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int compared = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Eigen::Vector3d a = u.scene.sphere.center + u.scene.sphere.radius * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
    if (!hull.Contains(a)) continue;
    ++compared;
    EXPECT_EQ(recon_detail::SegmentInsideHullByViews(hull, a, u.center), recon_detail::SegmentInsideHull(hull, a, u.center));
  }
  EXPECT_GE(compared, 50);
}

// The view-by-view segment test with a star certificate around the segments' end (as the
// classification marches them, from surface points to a centre): the same answers as without it,
// and every segment taken as inside has 4001 evenly spaced points inside; the certified stretches
// are left out, so it reads fewer cells. Also where the images cut the segments off (the close-up
// torus: a view marches only the part of a segment in its image).
TEST(MultiCenter, StarCertificatesSpareTheViewByViewTestItsCertifiedStretches) {
  for (const NonStarScene& t : NonStarScenesAndCloseUpTorus()) {
    SCOPED_TRACE(t.name);
    const VisualHullTest& hull = *t.scene.hull;
    const recon_detail::StarCertificate certificate = recon_detail::MakeStarCertificate(hull, t.center);
    ASSERT_GE(certificate.ValidViews(), 1u);
    std::mt19937 rng(13);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    int inside = 0, rejected = 0, tested = 0;
    std::uint64_t reads_plain = 0, reads_certified = 0;
    int view_plain = 0, view_certified = 0;
    for (int trial = 0; trial < 100000 && tested < 600; ++trial) {
      const Eigen::Vector3d x = t.scene.sphere.center + t.scene.sphere.radius * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
      if (!hull.Contains(x)) continue;
      ++tested;
      const bool plain = recon_detail::SegmentInsideHullByViews(hull, x, t.center, 1.0, &reads_plain, &view_plain);
      const bool certified =
          recon_detail::SegmentInsideHullByViews(hull, x, t.center, 1.0, &reads_certified, &view_certified, &certificate);
      EXPECT_EQ(plain, certified) << "from " << x.transpose();
      if (certified) {
        ++inside;
        bool all_inside = true;
        for (int k = 0; k <= 4000 && all_inside; ++k) all_inside = hull.Contains(x + (k / 4000.0) * (t.center - x));
        EXPECT_TRUE(all_inside) << "from " << x.transpose();
      } else {
        ++rejected;
      }
    }
    std::cout << t.name << ": " << inside << " segments inside, " << rejected << " leave the hull; field reads "
              << reads_plain << " -> " << reads_certified << " with the certificate\n";
    EXPECT_EQ(tested, 600);
    EXPECT_GE(inside, 50);
    EXPECT_GE(rejected, 50);
    EXPECT_LT(reads_certified, reads_plain * 3 / 4);
  }
}

// The multi-centre classification with the star certificates is the full march's: the same
// centres, the same seen / hidden / lost / duplicate points, the same merged surface.
TEST(MultiCenter, StarCertificatesLeaveTheClassificationUnchanged) {
  for (const NonStarScene& t : NonStarScenes()) {
    SCOPED_TRACE(t.name);
    SphereCompressionOptions o;
    o.grid_resolution = 12;
    const double radius = t.scene.sphere.radius + (t.center - t.scene.sphere.center).norm();
    CoverageOptions full, certified;
    full.star_certificates = false;
    MultiCenterSummary summary_full, summary_certified;
    const auto surface_full = CompressSphereCovered(t.scene.hull, t.center, radius, o, full, &summary_full);
    const auto surface_certified = CompressSphereCovered(t.scene.hull, t.center, radius, o, certified, &summary_certified);
    ASSERT_EQ(summary_full.centers.size(), summary_certified.centers.size());
    EXPECT_GE(summary_full.centers.size(), 2u);
    for (std::size_t b = 0; b < summary_full.centers.size(); ++b) {
      const CenterSummary &a = summary_full.centers[b], &c = summary_certified.centers[b];
      EXPECT_EQ(a.center, c.center) << "centre " << b;
      EXPECT_EQ(a.surface, c.surface) << "centre " << b;
      EXPECT_EQ(a.hidden, c.hidden) << "centre " << b;
      EXPECT_EQ(a.lost, c.lost) << "centre " << b;
      EXPECT_EQ(a.duplicates, c.duplicates) << "centre " << b;
      EXPECT_EQ(a.covered, c.covered) << "centre " << b;
    }
    EXPECT_EQ(summary_full.points_fixed, summary_certified.points_fixed);
    EXPECT_EQ(summary_full.points_lost, summary_certified.points_lost);
    EXPECT_LT(summary_certified.projections_tested, summary_full.projections_tested);
    ASSERT_EQ(surface_full->positions.size(), surface_certified->positions.size());
    for (std::size_t i = 0; i < surface_full->positions.size(); ++i) {
      EXPECT_EQ(surface_full->states[i], surface_certified->states[i]) << i;
      EXPECT_EQ(surface_full->positions[i], surface_certified->positions[i]) << i;
      EXPECT_EQ(surface_full->topology->neighbors[i], surface_certified->topology->neighbors[i]) << i;
    }
    std::cout << t.name << ": " << summary_certified.message << "; classification " << summary_full.classify_ms
              << " -> " << summary_certified.classify_ms << " ms\n";
  }
}

}  // namespace
}  // namespace fvg
