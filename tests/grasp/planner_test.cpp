#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "fvg/grasp/global_search.h"
#include "fvg/grasp/planner.h"
#include "fvg/grasp/synthetic.h"
#include "fvg_test.h"

namespace fvg {
namespace {

constexpr double kDeg = M_PI / 180.0;

struct PlanRun {
  PlannerResult result;
  std::vector<PlannerStepResult> steps;
};

PlanRun PlanOnShape(const AnalyticShape& shape, int grid_resolution, int steps, const LocalPlannerOptions& options = {}) {
  auto topology = MakeSphereGridTopology(grid_resolution);
  const SurfaceSnapshot final_surface = SampleShapeSnapshot(shape, topology);
  const auto sequence = MakeCompressionSequence(final_surface, 1.15 * shape.MaxRadius(), steps);
  LocalGraspPlanner planner(MakeTriFingerHand(), options);
  EXPECT_TRUE(planner.Initialize(sequence.front()));
  PlanRun run;
  for (const auto& s : sequence) {
    run.steps.push_back(planner.Update(s));
    if (planner.Finished()) break;
  }
  run.result = planner.Result();
  return run;
}

TEST(PlannerTest, InitialGraspOnTheSphereIsEquilateralAndForceClosure) {
  const AnalyticShape sphere = AnalyticShape::Sphere(Eigen::Vector3d(0, 0, 0.07), 0.07);
  const SurfaceSnapshot first = SampleShapeSnapshot(sphere, MakeSphereGridTopology(16));
  LocalGraspPlanner planner(MakeTriFingerHand());
  ASSERT_TRUE(planner.Initialize(first));
  const Grasp& ideal = planner.Result().initial_grasp;
  ASSERT_EQ(ideal.contacts.size(), 3u);
  EXPECT_TRUE(ideal.acceptable) << ideal.rejection;
  EXPECT_NEAR(ideal.geometry.cei_deg, 0.0, 1e-6);
  EXPECT_NEAR(ideal.geometry.eegi_deg, 0.0, 1e-6);
  EXPECT_NEAR(ideal.geometry.prism_area, 3 * std::sqrt(3.0) * 0.07 * 0.07, 1e-6);
  for (const auto& c : ideal.contacts) {
    EXPECT_NEAR(c.position.z(), 0.07, 1e-9);  // the horizontal plane through c
    EXPECT_NEAR((c.position - sphere.center).norm(), 0.07, 1e-9);
  }
  EXPECT_TRUE(ideal.wrench.force_closure);
  EXPECT_GT(ideal.wrench.epsilon_l1, 0.0);
  for (double mu : {0.05, 0.3, 1.0}) {
    WrenchQualityOptions w;
    w.friction = mu;
    std::vector<Eigen::Vector3d> p, n;
    for (const auto& c : ideal.contacts) { p.push_back(c.position); n.push_back(c.normal); }
    EXPECT_TRUE(EvaluateWrenchQuality(p, n, sphere.center, w).force_closure) << "mu " << mu;
  }
  // Snapped to the grid each contact is off by at most half a cell (90/16 deg wide) in each grid
  // angle, i.e. less than one cell in direction: CEI and EEGI stay below one cell's angle.
  const Grasp& target = planner.Result().grasp;
  EXPECT_TRUE(target.acceptable);
  EXPECT_LT(target.geometry.cei_deg, 90.0 / 16);
  EXPECT_LT(target.geometry.eegi_deg, 90.0 / 16);
  // Fingertips reach the contacts.
  for (int f = 0; f < 3; ++f) {
    EXPECT_LT((FingertipPosition(planner.hand().fingers[f], planner.Result().palm.world_from_palm,
                                 target.contacts[f].joints) - target.contacts[f].position).norm(), 2e-4);
  }
}

bool OnRoundedEdge(const AnalyticShape& prism, const Eigen::Vector3d& p) {
  const Eigen::Vector3d q = p - prism.center;
  const double core = prism.half_width - prism.edge_radius;
  return std::abs(q.x()) > core + 1e-6 && std::abs(q.y()) > core + 1e-6;
}

bool OnFlatFace(const AnalyticShape& prism, const Eigen::Vector3d& p) {
  const Eigen::Vector3d q = p - prism.center;
  const double core = prism.half_width - prism.edge_radius;
  return std::abs(q.z()) < prism.half_height - 1e-6 && (std::abs(q.x()) <= core + 1e-6 || std::abs(q.y()) <= core + 1e-6);
}

// Paper Fig. 8: two fingers on the rounded edges, the third on the opposite face.
Grasp ExpectFigure8(PlannerObjective objective) {
  const AnalyticShape prism = AnalyticShape::SmoothPrism(Eigen::Vector3d(0, 0, 0.06), 0.04, 0.02, 0.06);
  LocalPlannerOptions options;
  options.objective = objective;
  const PlanRun run = PlanOnShape(prism, 20, 25, options);
  const PlannerResult& result = run.result;
  EXPECT_EQ(result.status, PlannerStatus::kConverged) << result.message;
  const Grasp& g = result.grasp;
  EXPECT_TRUE(g.acceptable);
  int edges = 0, faces = 0;
  Eigen::Vector3d edge_normals = Eigen::Vector3d::Zero(), face_normal = Eigen::Vector3d::Zero();
  for (const auto& c : g.contacts) {
    const Eigen::Vector3d truth = prism.Normal(c.position);
    if (OnRoundedEdge(prism, c.position)) { ++edges; edge_normals += truth; }
    if (OnFlatFace(prism, c.position)) { ++faces; face_normal = truth; }
  }
  EXPECT_EQ(edges, 2);
  EXPECT_EQ(faces, 1);
  // The face is the one opposite the two edges.
  EXPECT_GT((-edge_normals.normalized()).dot(face_normal), std::cos(20 * kDeg));
  EXPECT_LT(g.geometry.cei_deg, 15.0);
  EXPECT_LT(g.geometry.eegi_deg, 10.0);
  EXPECT_TRUE(g.wrench.force_closure);
  std::cout << "[ smooth prism, objective " << ToString(objective) << " ] CEI " << g.geometry.cei_deg << " deg, EEGI " << g.geometry.eegi_deg
            << " deg, prism area " << g.geometry.prism_area << " m^2, epsilon " << g.wrench.epsilon_l1
            << ", snapshots " << result.snapshots << ", moves " << result.moves << "\n";
  return g;
}

TEST(PlannerTest, SmoothPrismEndsWithTwoFingersOnTheRoundedEdgesAndOneOnTheOppositeFace) {
  ExpectFigure8(PlannerObjective::kPrismArea);
}

// The penalised objective keeps the grasp coplanar and equilateral: below the paper's
// CEI 9.20 deg and EEGI 2.89 deg on this prism.
TEST(PlannerTest, PenalizedObjectiveBeatsThePaperFiguresOnTheSmoothPrism) {
  const Grasp g = ExpectFigure8(PlannerObjective::kPenalizedArea);
  EXPECT_LT(g.geometry.cei_deg, 9.20);
  EXPECT_LT(g.geometry.eegi_deg, 2.89);
}

TEST(PlannerTest, EveryCombinationIsCountedOnce) {
  const AnalyticShape ellipsoid = AnalyticShape::Ellipsoid(Eigen::Vector3d(0, 0, 0.05), Eigen::Vector3d(0.06, 0.045, 0.05));
  const PlanRun run = PlanOnShape(ellipsoid, 12, 8);
  long long total = 0;
  for (const auto& step : run.steps) {
    long long sum = step.discarded.passed;
    for (long long c : step.discarded.by_reason) sum += c;
    EXPECT_EQ(sum, step.discarded.evaluated);
    // At least one full 9^3 neighbourhood per step (fewer only at the 7-neighbour cube corners).
    EXPECT_GE(step.discarded.evaluated, 8 * 8 * 8);
    total += step.discarded.evaluated;
  }
  EXPECT_EQ(total, run.result.discarded.evaluated);
  EXPECT_NE(run.result.status, PlannerStatus::kRunning);
}

TEST(PlannerTest, EndsWhenEveryCandidateIsDroppedWithThePaperRule) {
  // Thresholds no grasp can meet after the first surface: every candidate fails.
  LocalPlannerOptions options = LocalPlannerOptions::Paper();
  options.max_eegi_deg = 0.0;
  const AnalyticShape ellipsoid = AnalyticShape::Ellipsoid(Eigen::Vector3d(0, 0, 0.05), Eigen::Vector3d(0.06, 0.045, 0.05));
  const PlanRun run = PlanOnShape(ellipsoid, 12, 6, options);
  EXPECT_EQ(run.result.status, PlannerStatus::kAllCandidatesDropped);
  EXPECT_GT(run.result.discarded[DiscardReason::kEegi], 0);
  EXPECT_EQ(run.result.discarded.passed, 0);
}

TEST(PlannerTest, UnreachableInitialGraspIsReported) {
  const AnalyticShape big = AnalyticShape::Sphere(Eigen::Vector3d(0, 0, 0.5), 0.5);
  LocalGraspPlanner planner(MakeTriFingerHand());
  EXPECT_FALSE(planner.Initialize(SampleShapeSnapshot(big, MakeSphereGridTopology(8))));
  EXPECT_EQ(planner.status(), PlannerStatus::kInitialGraspUnreachable);
  EXPECT_TRUE(planner.Finished());
}

TEST(PlannerTest, FourFingerHandPlansOnAnEllipsoid) {
  const AnalyticShape ellipsoid = AnalyticShape::Ellipsoid(Eigen::Vector3d(0, 0, 0.05), Eigen::Vector3d(0.05, 0.05, 0.04));
  auto topology = MakeSphereGridTopology(12);
  const auto sequence = MakeCompressionSequence(SampleShapeSnapshot(ellipsoid, topology), 0.06, 5);
  LocalGraspPlanner planner(MakeSymmetricHand(4));
  ASSERT_TRUE(planner.Initialize(sequence.front()));
  for (const auto& s : sequence) planner.Update(s);
  const auto& r = planner.Result();
  EXPECT_EQ(r.status, PlannerStatus::kConverged) << r.message;
  EXPECT_EQ(r.grasp.contacts.size(), 4u);
  EXPECT_TRUE(r.grasp.wrench.force_closure);
}

TEST(PlannerTest, ThreadedModeOnTheNewestSnapshotFinishes) {
  const AnalyticShape ellipsoid = AnalyticShape::Ellipsoid(Eigen::Vector3d(0, 0, 0.05), Eigen::Vector3d(0.06, 0.045, 0.05));
  auto topology = MakeSphereGridTopology(12);
  const auto sequence = MakeCompressionSequence(SampleShapeSnapshot(ellipsoid, topology), 0.07, 10);
  SnapshotChannel channel;
  channel.Publish(std::make_shared<const SurfaceSnapshot>(sequence.front()));
  LocalGraspPlanner planner(MakeTriFingerHand());
  std::thread reconstruction([&] {
    for (const auto& s : sequence) channel.Publish(std::make_shared<const SurfaceSnapshot>(s));
  });
  const PlannerResult& r = RunPlannerOnChannel(planner, channel);
  reconstruction.join();
  EXPECT_TRUE(planner.Finished());
  EXPECT_NE(r.status, PlannerStatus::kRunning);
  EXPECT_GE(r.snapshots, 1);
}

}  // namespace
}  // namespace fvg

namespace fvg {
namespace {

TEST(GlobalSearchTest, FindsAGraspAtLeastAsGoodAsTheLocalOne) {
  const AnalyticShape ellipsoid = AnalyticShape::Ellipsoid(Eigen::Vector3d(0, 0, 0.05), Eigen::Vector3d(0.06, 0.045, 0.05));
  auto topology = MakeSphereGridTopology(10);
  const auto sequence = MakeCompressionSequence(SampleShapeSnapshot(ellipsoid, topology), 0.07, 6);
  LocalGraspPlanner planner(MakeTriFingerHand());
  ASSERT_TRUE(planner.Initialize(sequence.front()));
  for (const auto& s : sequence) planner.Update(s);
  const PlannerResult& local = planner.Result();
  ASSERT_TRUE(local.grasp.acceptable);
  GlobalSearchOptions options;
  options.normal_tolerance_deg = 30;
  const GlobalSearchResult global =
      GlobalGraspSearch(planner.hand(), local.palm.world_from_palm, sequence.back(), planner.options(), options);
  ASSERT_TRUE(global.found) << global.message;
  EXPECT_TRUE(global.best.acceptable);
  EXPECT_GE(global.best.score, local.grasp.score * (1 - 1e-9));
  EXPECT_LE(global.best.geometry.cei_deg, 15.0);
  EXPECT_LE(global.best.geometry.eegi_deg, 10.0);
  long long sum = global.discarded.passed;
  for (long long c : global.discarded.by_reason) sum += c;
  EXPECT_EQ(sum, global.triples_evaluated);
}

}  // namespace
}  // namespace fvg
