#include <gtest/gtest.h>

#include <array>
#include <numbers>
#include <cmath>
#include <random>
#include <thread>

#include "fvg/core/error.h"
#include "fvg/grasp/global_search.h"
#include "fvg/grasp/normals.h"
#include "fvg/grasp/plan_surface.h"
#include "fvg/grasp/planner.h"
#include "fvg/grasp/synthetic.h"
#include "fvg/grasp/trajectory.h"
#include "fvg/hand/kinematics.h"
#include "fvg_test.h"

namespace fvg {
namespace {

struct PlanRun {
  PlannerResult result;
  std::vector<PlannerStepResult> steps;
  std::vector<SurfaceSnapshot> sequence;
};

PlanRun PlanOnShape(const AnalyticShape& shape, int grid_resolution, int steps, const LocalPlannerOptions& options = {},
                    const HandModel& hand = MakeTriFingerHand()) {
  auto topology = MakeSphereGridTopology(grid_resolution);
  const SurfaceSnapshot final_surface = SampleShapeSnapshot(shape, topology);
  PlanRun run;
  run.sequence = MakeCompressionSequence(final_surface, 1.15 * shape.MaxRadius(), steps);
  LocalGraspPlanner planner(hand, options);
  EXPECT_TRUE(planner.Initialize(run.sequence.front()));
  for (const auto& s : run.sequence) {
    run.steps.push_back(planner.Update(s));
    if (planner.Finished()) break;
  }
  run.result = planner.Result();
  return run;
}

// The planner's normals of a snapshot (PCL on the non-lost points, as the planner estimates them).
std::vector<Eigen::Vector3d> PclNormals(const SurfaceSnapshot& s) {
  return EstimateOutwardNormals(s.positions, s.topology->directions);
}

AnalyticShape Prism() { return AnalyticShape::SmoothPrism(Eigen::Vector3d(0, 0, 0.06), 0.04, 0.02, 0.06); }

TEST(PlannerTest, InitialGraspOnTheSphereIsEquilateralAndForceClosure) {
  const AnalyticShape sphere = AnalyticShape::Sphere(Eigen::Vector3d(0, 0, 0.07), 0.07);
  const SurfaceSnapshot first = SampleShapeSnapshot(sphere, MakeSphereGridTopology(16));
  LocalGraspPlanner planner(MakeTriFingerHand());
  ASSERT_TRUE(planner.Initialize(first));
  const Grasp& ideal = planner.Result().initial_grasp;
  ASSERT_EQ(ideal.contacts.size(), 3u);
  EXPECT_TRUE(ideal.acceptable) << ideal.RejectionName();
  EXPECT_NEAR(ideal.geometry.cei_deg, 0.0, 1e-6);
  EXPECT_NEAR(ideal.geometry.eegi_deg, 0.0, 1e-6);
  EXPECT_NEAR(ideal.geometry.prism_area, 3 * std::sqrt(3.0) * 0.07 * 0.07, 1e-6);
  for (const auto& c : ideal.contacts) {
    EXPECT_NEAR(c.position.z(), 0.07, 1e-9);  // the horizontal plane through c
    EXPECT_NEAR((c.position - sphere.center).norm(), 0.07, 1e-9);
  }
  EXPECT_TRUE(ideal.wrench.force_closure);
  EXPECT_GT(ideal.wrench.epsilon_l1, 0.0);
  EXPECT_NEAR(ideal.wrench.torque_scale, 0.07, 1e-9);  // the sphere's radius: one length per object
  for (double mu : {0.05, 0.3, 1.0}) {
    WrenchQualityOptions w;
    w.friction = mu;
    w.torque_scale = 0.07;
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

TEST(PlannerTest, InitialPlaneIsRaisedAboveTheTableClearance) {
  // A flat object: its centre (z = 0.012) is barely above the 1 cm clearance, so the paper's plane
  // through c would put the target's ring under it. The plane rises to clearance + 1.5 grid cells.
  const AnalyticShape flat = AnalyticShape::Ellipsoid(Eigen::Vector3d(0, 0, 0.012), Eigen::Vector3d(0.06, 0.05, 0.012));
  const auto sequence = MakeCompressionSequence(SampleShapeSnapshot(flat, MakeSphereGridTopology(16)), 0.07, 4);
  LocalPlannerOptions options;
  options.min_contact_height = 0.01;
  LocalGraspPlanner planner(MakeTriFingerHand(), options);
  ASSERT_TRUE(planner.Initialize(sequence.front()));
  for (const auto& c : planner.Result().initial_grasp.contacts) EXPECT_GT(c.position.z(), 0.01 + 0.004);
  for (const auto& c : planner.Result().grasp.contacts) EXPECT_GT(c.position.z(), 0.01);
}

// The objectives on a sphere, where their optima are known: every tangent triangle that is not
// equilateral has a larger area than the equilateral one (area = r^2 sum tan(theta_i / 2), convex
// in the central angles), so the paper's rule drives EEGI to its threshold; the lexicographic
// objective keeps D near 0 (its optimum: coplanar, equilateral).
TEST(PlannerTest, ObjectivesOnASphereReachTheirKnownOptima) {
  const AnalyticShape sphere = AnalyticShape::Sphere(Eigen::Vector3d(0, 0, 0.06), 0.06);
  LocalPlannerOptions area;
  area.objective = PlannerObjective::kPaperArea;
  const PlanRun by_area = PlanOnShape(sphere, 16, 6, area);
  ASSERT_EQ(by_area.result.status, PlannerStatus::kConverged) << by_area.result.message;
  EXPECT_GT(by_area.result.grasp.geometry.eegi_deg, 0.7 * area.max_eegi_deg);
  EXPECT_LE(by_area.result.grasp.geometry.eegi_deg, area.max_eegi_deg);

  const PlanRun by_order = PlanOnShape(sphere, 16, 6);  // the default: lexicographic
  ASSERT_EQ(by_order.result.status, PlannerStatus::kConverged) << by_order.result.message;
  const Grasp& g = by_order.result.grasp;
  EXPECT_LT(g.deviation, 0.1);
  EXPECT_LT(g.geometry.eegi_deg, 2.0);
  EXPECT_LT(g.geometry.prism_area, by_area.result.grasp.geometry.prism_area);
  EXPECT_GT(g.wrench.epsilon_l1, by_area.result.grasp.wrench.epsilon_l1);
}

// The smooth prism of the paper's Fig. 8 with the default objective: below the paper's CEI 9.20
// deg and EEGI 2.89 deg, force closure, epsilon at least the penalised objective's. (No contact
// layout is asserted: under the area criterion three fingers on rounded edges beat the paper's
// "two edges, one face" by 4 % (PaperLayoutIsNotTheAreaOptimum), and on a sampled surface the
// local optimum of D is a matter of the grid.)
TEST(PlannerTest, DefaultObjectiveBeatsThePaperFiguresOnTheSmoothPrism) {
  const PlanRun run = PlanOnShape(Prism(), 20, 25);
  ASSERT_EQ(run.result.status, PlannerStatus::kConverged) << run.result.message;
  const Grasp& g = run.result.grasp;
  EXPECT_TRUE(g.acceptable);
  EXPECT_LT(g.geometry.cei_deg, 9.20);
  EXPECT_LT(g.geometry.eegi_deg, 2.89);
  EXPECT_TRUE(g.wrench.force_closure);
  LocalPlannerOptions penalized;
  penalized.objective = PlannerObjective::kPenalized;
  const PlanRun other = PlanOnShape(Prism(), 20, 25, penalized);
  EXPECT_GE(g.wrench.epsilon_l1, other.result.grasp.wrench.epsilon_l1 - 1e-9);
  std::cout << "[ smooth prism ] lexicographic: CEI " << g.geometry.cei_deg << " EEGI " << g.geometry.eegi_deg
            << " epsilon " << g.wrench.epsilon_l1 << "; penalized: epsilon " << other.result.grasp.wrench.epsilon_l1
            << "\n";
}

// The audit point, worked by hand: the outer triangle of three equilateral normals at
// theta, theta + 120, theta + 240 on the rounded square (half width w, edge radius r) has height
// H = sum of the support values h(phi) = (w - r)(|cos phi| + |sin phi|) + r and area H^2 / sqrt(3).
// theta = 0 is the paper's layout (one normal on a face), theta = 45 deg puts all three contacts
// on rounded edges: ((3.864 a + 3 r) / (3.732 a + 3 r))^2 = 1.040 with a = w - r = r = 0.02.
TEST(PlannerTest, PaperLayoutIsNotTheAreaOptimum) {
  const AnalyticShape prism = Prism();
  auto contact = [&](double phi_deg) {
    const double phi = phi_deg * (std::numbers::pi / 180.0);
    const double a = prism.half_width - prism.edge_radius;
    const Eigen::Vector3d n(std::cos(phi), std::sin(phi), 0.0);
    // The support point: the edge circle's centre plus r n (a face point when phi is a multiple of 90).
    const Eigen::Vector3d centre(std::abs(n.x()) > 1e-12 ? std::copysign(a, n.x()) : 0.0,
                                 std::abs(n.y()) > 1e-12 ? std::copysign(a, n.y()) : 0.0, 0.0);
    return std::make_pair(Eigen::Vector3d(prism.center + centre + prism.edge_radius * n), n);
  };
  auto area = [&](double theta) {
    std::vector<Eigen::Vector3d> p, n;
    for (double k : {0.0, 120.0, 240.0}) {
      const auto [point, normal] = contact(theta + k);
      p.push_back(point);
      n.push_back(normal);
    }
    const GraspGeometry g = EvaluateGraspGeometry(p, n);
    EXPECT_NEAR(g.eegi_deg, 0.0, 1e-9);
    EXPECT_NEAR(g.cei_deg, 0.0, 1e-9);
    return g.prism_area;
  };
  const double paper = area(0.0), edges = area(45.0);
  const double a = 0.02, r = 0.02;
  const double s45 = a * (std::sqrt(2.0) + 2 * (std::cos(15 * (std::numbers::pi / 180.0)) + std::sin(15 * (std::numbers::pi / 180.0)))) + 3 * r;
  const double s0 = a * (1.0 + 2 * (std::cos(60 * (std::numbers::pi / 180.0)) + std::sin(60 * (std::numbers::pi / 180.0)))) + 3 * r;
  EXPECT_NEAR(paper, s0 * s0 / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(edges, s45 * s45 / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(edges / paper, 1.040, 0.001);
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

// The criteria list and the planner agree: the first criterion a grasp's recorded values fail
// (FirstFailedCriterion) is the rejection the planner's evaluation gave it.
TEST(PlannerTest, RecordedCriteriaGiveTheSameRejection) {
  const AnalyticShape ellipsoid = AnalyticShape::Ellipsoid(Eigen::Vector3d(0, 0, 0.05), Eigen::Vector3d(0.06, 0.045, 0.05));
  const SurfaceSnapshot s = SampleShapeSnapshot(ellipsoid, MakeSphereGridTopology(10));
  const auto normals = PclNormals(s);
  LocalPlannerOptions options;
  options.min_contact_height = 0.02;
  const HandModel hand = MakeTriFingerHand();
  LocalGraspPlanner planner(hand, options);
  ASSERT_TRUE(planner.Initialize(s));
  const Rigid3d palm = planner.Result().palm.world_from_palm;
  std::mt19937 random(7);
  std::uniform_int_distribution<int> index(0, static_cast<int>(s.positions.size()) - 1);
  std::array<int, kDiscardReasonCount + 1> seen{};
  for (int trial = 0; trial < 150; ++trial) {
    const std::vector<int> indices = {index(random), index(random), index(random)};
    const Grasp g = EvaluateGraspOnSurface(hand, palm, s, normals, indices, options);
    const auto first = FirstFailedCriterion(g, options, hand);
    EXPECT_EQ(first.has_value(), g.rejection.has_value()) << "trial " << trial;
    if (first && g.rejection) {
      EXPECT_EQ(ToString(*first), g.RejectionName()) << "trial " << trial;
    }
    EXPECT_EQ(g.acceptable, !g.rejection.has_value());
    ++seen[g.rejection ? static_cast<int>(*g.rejection) : kDiscardReasonCount];
  }
  // Random triples fail for several reasons, and some pass.
  int reasons = 0;
  for (int r = 0; r < kDiscardReasonCount; ++r) reasons += seen[r] > 0;
  EXPECT_GE(reasons, 3);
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
  EXPECT_EQ(run.result.last_acceptable_iteration, -1);
  EXPECT_FALSE(run.result.grasp.acceptable);
}

// After every candidate is dropped at an intermediate snapshot, the reported grasp is the last
// acceptable target re-scored on the final surface: its positions, indices and CEI/EEGI are those
// of the final surface, epsilon uses the final surface's scale, and the trajectories close onto it.
TEST(PlannerTest, AfterAllDroppedTheGraspIsScoredOnTheFinalSurface) {
  // The paper's rule with a tight EEGI threshold: near-equilateral on the first (spherical)
  // snapshots, every neighbour fails once the elongated ellipsoid emerges.
  LocalPlannerOptions options = LocalPlannerOptions::Paper();
  options.max_eegi_deg = 4.0;
  const AnalyticShape ellipsoid = AnalyticShape::Ellipsoid(Eigen::Vector3d(0, 0, 0.05), Eigen::Vector3d(0.07, 0.035, 0.05));
  const PlanRun run = PlanOnShape(ellipsoid, 16, 12, options);
  const PlannerResult& r = run.result;
  ASSERT_EQ(r.status, PlannerStatus::kAllCandidatesDropped) << r.message;
  const SurfaceSnapshot& final_surface = run.sequence.back();
  ASSERT_GE(r.last_acceptable_iteration, 0) << "no acceptable target before the drop: " << r.message;
  EXPECT_LT(r.dropped_at_iteration, final_surface.iteration);  // an intermediate snapshot
  EXPECT_LT(r.last_acceptable_iteration, final_surface.iteration);
  EXPECT_EQ(r.grasp.snapshot_iteration, final_surface.iteration);
  const auto normals = PclNormals(final_surface);
  std::vector<Eigen::Vector3d> p, n;
  for (const auto& c : r.grasp.contacts) {
    EXPECT_EQ(c.position, final_surface.positions[c.grid_index]);
    EXPECT_LT((c.normal - normals[c.grid_index]).norm(), 1e-6);
    p.push_back(c.position);
    n.push_back(c.normal);
  }
  const GraspGeometry truth = EvaluateGraspGeometry(p, n);
  EXPECT_NEAR(r.grasp.geometry.cei_deg, truth.cei_deg, 1e-12);
  EXPECT_NEAR(r.grasp.geometry.eegi_deg, truth.eegi_deg, 1e-12);
  EXPECT_NEAR(r.torque_scale, ObjectTorqueScale(final_surface), 1e-15);
  EXPECT_NE(r.message.find("final surface"), std::string::npos) << r.message;
  const auto trajectories = PlanFingerTrajectories(r, MakeTriFingerHand());
  for (std::size_t f = 0; f < trajectories.size(); ++f)
    EXPECT_EQ(trajectories[f].Path().back(), final_surface.positions[r.grasp.contacts[f].grid_index]);
}

// The stuck case of AfterAllDroppedTheGraspIsScoredOnTheFinalSurface (the paper's rule, EEGI <= 4
// deg, a 7 x 3.5 x 5 cm ellipsoid): the local grasp fails EEGI on the final surface. The ellipse
// of its equator has a normal in every direction, so an acceptable grasp exists (three contacts
// whose true normals are 120 deg apart in one plane); the restart from the global search's best
// grasp must report one, acceptable on the final surface and on the true shape, with the figures
// of a fresh evaluation there, and keep the local grasp's failure as its report.
TEST(PlannerTest, RestartFromTheGlobalSearchFindsAnAcceptableGraspWhenTheLocalOneFails) {
  const AnalyticShape ellipsoid = AnalyticShape::Ellipsoid(Eigen::Vector3d(0, 0, 0.05), Eigen::Vector3d(0.07, 0.035, 0.05));
  const SurfaceSnapshot surface = SampleShapeSnapshot(ellipsoid, MakeSphereGridTopology(16));
  SurfacePlanOptions options;
  options.planner = LocalPlannerOptions::Paper();
  options.planner.max_eegi_deg = 4.0;
  options.replay_steps = 12;
  options.global_search = false;
  const HandModel hand = MakeTriFingerHand();

  options.restart_from_global = false;
  const SurfacePlan local = PlanOnSurface(hand, surface, options);
  ASSERT_EQ(local.planner.status, PlannerStatus::kAllCandidatesDropped) << local.planner.message;
  ASSERT_FALSE(local.planner.grasp.acceptable);
  EXPECT_EQ(local.planner.source, GraspSource::kLocal);
  EXPECT_FALSE(local.planner.restart);
  EXPECT_FALSE(local.global);  // no restart, no global search asked for

  options.restart_from_global = true;
  const SurfacePlan plan = PlanOnSurface(hand, surface, options);
  const PlannerResult& r = plan.planner;
  ASSERT_TRUE(plan.global && plan.global->found) << "the global search runs for the restart";
  ASSERT_TRUE(r.restart);
  EXPECT_TRUE(r.restart->found);
  EXPECT_EQ(r.source, GraspSource::kRestartedFromGlobal) << r.message;
  EXPECT_EQ(r.restart->start, plan.global->best.indices());
  EXPECT_NE(r.restart->reason.find("eegi"), std::string::npos) << r.restart->reason;
  // The local failure stays as the report: the same grasp the run without restart ended with.
  EXPECT_EQ(r.restart->local_grasp.indices(), local.planner.grasp.indices());
  EXPECT_FALSE(r.restart->local_grasp.acceptable);
  EXPECT_EQ(r.status, PlannerStatus::kAllCandidatesDropped);  // the local search's end
  ASSERT_TRUE(r.grasp.acceptable) << r.message;
  EXPECT_GE(r.grasp.score, plan.global->best.score);  // the climb only improves on its start

  // A fresh evaluation on the final surface gives the reported figures.
  const SurfaceSnapshot& final_surface = plan.final_surface;
  EXPECT_EQ(r.grasp.snapshot_iteration, final_surface.iteration);
  const Grasp fresh = EvaluateGraspOnSurface(hand, r.palm.world_from_palm, final_surface, PclNormals(final_surface),
                                             r.grasp.indices(), options.planner);
  EXPECT_TRUE(fresh.acceptable) << fresh.RejectionName();
  EXPECT_NEAR(r.grasp.geometry.cei_deg, fresh.geometry.cei_deg, 1e-9);
  EXPECT_NEAR(r.grasp.geometry.eegi_deg, fresh.geometry.eegi_deg, 1e-9);
  EXPECT_NEAR(r.grasp.geometry.prism_area, fresh.geometry.prism_area, 1e-12);
  EXPECT_NEAR(r.grasp.score, fresh.score, 1e-12);
  EXPECT_NEAR(r.grasp.wrench.epsilon_l1, fresh.wrench.epsilon_l1, 1e-9);
  EXPECT_EQ(r.grasp.wrench.force_closure, fresh.wrench.force_closure);
  EXPECT_TRUE(r.grasp.wrench.force_closure);
  EXPECT_NEAR(r.torque_scale, ObjectTorqueScale(final_surface), 1e-15);

  // On the true shape (the contacts are exact surface samples; the true normals): within the
  // thresholds up to the normal estimation's error on this grid (< 2 deg mean on an ellipsoid).
  std::vector<Eigen::Vector3d> p, n;
  for (const auto& c : r.grasp.contacts) {
    EXPECT_NEAR((c.position - ellipsoid.center).norm(),
                ellipsoid.RadialDistance((c.position - ellipsoid.center).normalized()), 1e-9);
    p.push_back(c.position);
    n.push_back(ellipsoid.Normal(c.position));
  }
  const GraspGeometry truth = EvaluateGraspGeometry(p, n);
  EXPECT_LE(truth.cei_deg, options.planner.max_cei_deg + 2.0);
  EXPECT_LE(truth.eegi_deg, options.planner.max_eegi_deg + 2.0);
  EXPECT_TRUE(EvaluateWrenchQuality(p, n, final_surface.center, ScaledWrenchOptions(options.planner.wrench, final_surface))
                  .force_closure);

  // The trajectories end on the restarted grasp.
  ASSERT_EQ(plan.trajectories.size(), r.grasp.contacts.size());
  for (std::size_t f = 0; f < plan.trajectories.size(); ++f)
    EXPECT_EQ(plan.trajectories[f].Path().back(), r.grasp.contacts[f].position);
}

// A tall object reconstructed around a centre low inside it (as the deepest point of a visual
// hull often is): a smooth prism 21 cm tall and 10 cm wide on the table, sampled along the grid's
// rays from 2 cm above the table. The replay's sphere around that centre has a radius of 0.23 m;
// the palm the local search keeps from it lies inside the prism on the final surface (15.5 cm
// up), so no grasp holds with it (link_surface: every finger's links start inside). A palm chosen
// for the final surface (ChoosePalmForSurface) must give a grasp that holds there and on the true
// prism, with the palm above the prism's top.
TEST(PlannerTest, ARestartWithAPalmChosenForTheSurfaceHoldsATallObject) {
  const AnalyticShape prism = AnalyticShape::SmoothPrism(Eigen::Vector3d(0, 0, 0.105), 0.05, 0.01, 0.105);
  const Eigen::Vector3d low_center(0, 0, 0.02);
  auto topology = MakeSphereGridTopology(24);
  SurfaceSnapshot surface;
  surface.center = low_center;
  surface.topology = topology;
  surface.final = true;
  for (const Eigen::Vector3d& d : topology->directions) {
    double inside = 0.0, outside = 0.5;  // the ray leaves the convex prism once: bisect its exit
    for (int k = 0; k < 60; ++k) {
      const double mid = 0.5 * (inside + outside);
      (prism.Contains(low_center + mid * d) ? inside : outside) = mid;
    }
    surface.positions.push_back(low_center + inside * d);
    surface.states.push_back(PointState::kFixed);
  }
  SurfacePlanOptions options;
  options.planner.min_contact_height = kDefaultTableClearance;
  options.replay_steps = 10;
  const HandModel hand = MakeTriFingerHand();

  options.rechoose_palm = false;
  const SurfacePlan kept = PlanOnSurface(hand, surface, options);
  ASSERT_TRUE(kept.planner.restart) << kept.planner.message;
  EXPECT_FALSE(GraspHolds(kept.planner.grasp)) << kept.planner.message;
  EXPECT_FALSE(kept.surface_palm);
  EXPECT_LT(kept.planner.palm.world_from_palm.translation.z(), 0.21);  // inside the prism
  EXPECT_EQ(kept.planner.grasp.RejectionName(), "link_surface");

  options.rechoose_palm = true;
  const SurfacePlan plan = PlanOnSurface(hand, surface, options);
  const PlannerResult& r = plan.planner;
  ASSERT_TRUE(plan.surface_palm && plan.surface_palm->found) << r.message;
  ASSERT_TRUE(r.restart);
  EXPECT_TRUE(r.restart->found) << r.message;
  EXPECT_TRUE(r.restart->palm_rechosen);
  EXPECT_EQ(r.source, GraspSource::kRestartedFromGlobal);
  ASSERT_TRUE(GraspHolds(r.grasp)) << r.message;
  EXPECT_TRUE(r.palm.world_from_palm.translation.isApprox(plan.surface_palm->world_from_palm.translation));
  EXPECT_GT(r.palm.world_from_palm.translation.z(), 0.21);  // above the top, not inside the prism
  // On the true prism: the contacts are on it (exact samples) and hold with its true normals.
  std::vector<Eigen::Vector3d> p, n;
  for (const auto& c : r.grasp.contacts) {
    EXPECT_GE(c.position.z(), kDefaultTableClearance);
    p.push_back(c.position);
    n.push_back(prism.Normal(c.position));
  }
  EXPECT_TRUE(EvaluateWrenchQuality(p, n, surface.center, ScaledWrenchOptions(options.planner.wrench, surface))
                  .force_closure);
}

// No acceptable grasp anywhere (EEGI <= 0 deg): the restart finds nothing to start from, the
// local grasp and its failure are reported, and the restart says why it ran.
TEST(PlannerTest, WithoutAnyAcceptableGraspTheFailureIsReported) {
  const AnalyticShape ellipsoid = AnalyticShape::Ellipsoid(Eigen::Vector3d(0, 0, 0.05), Eigen::Vector3d(0.06, 0.045, 0.05));
  SurfacePlanOptions options;
  options.planner = LocalPlannerOptions::Paper();
  options.planner.max_eegi_deg = 0.0;
  options.replay_steps = 6;
  const SurfaceSnapshot surface = SampleShapeSnapshot(ellipsoid, MakeSphereGridTopology(8));
  options.rechoose_palm = false;
  const SurfacePlan plan = PlanOnSurface(MakeTriFingerHand(), surface, options);
  const PlannerResult& r = plan.planner;
  ASSERT_TRUE(plan.global);
  EXPECT_FALSE(plan.global->found);
  EXPECT_EQ(r.status, PlannerStatus::kAllCandidatesDropped);
  EXPECT_EQ(r.source, GraspSource::kLocal);
  ASSERT_TRUE(r.restart);
  EXPECT_FALSE(r.restart->found);
  EXPECT_TRUE(r.restart->start.empty());
  EXPECT_FALSE(r.grasp.acceptable);
  EXPECT_EQ(r.restart->local_grasp.indices(), r.grasp.indices());
  EXPECT_NE(r.message.find("no acceptable grasp to restart from"), std::string::npos) << r.message;

  // With a palm chosen for the surface, the restart climbs from that palm's initial grasp, finds
  // nothing either, and the local grasp, its palm and its failure stay the report.
  options.rechoose_palm = true;
  const SurfacePlan again = PlanOnSurface(MakeTriFingerHand(), surface, options);
  const PlannerResult& a = again.planner;
  ASSERT_TRUE(again.surface_palm && again.surface_palm->found) << again.surface_palm->message;
  ASSERT_TRUE(again.surface_palm_grasp && a.restart);
  EXPECT_FALSE(a.restart->found);
  EXPECT_TRUE(a.restart->palm_rechosen);
  EXPECT_EQ(a.restart->start, again.surface_palm_grasp->indices());
  EXPECT_EQ(a.source, GraspSource::kLocal);
  EXPECT_EQ(a.grasp.indices(), r.grasp.indices());
  EXPECT_TRUE(a.palm.world_from_palm.translation.isApprox(r.palm.world_from_palm.translation));
  EXPECT_NE(a.message.find("found no grasp that holds"), std::string::npos) << a.message;
}

// epsilon's torque scale is one length per object: the same for every grasp on a surface, so
// epsilon of a grasp does not depend on which other grasps are evaluated (with lambda = the
// largest contact distance of each grasp, moving one contact outward rescaled every torque).
TEST(PlannerTest, EpsilonOfAGraspDoesNotDependOnTheOtherGraspsEvaluated) {
  const AnalyticShape ellipsoid = AnalyticShape::Ellipsoid(Eigen::Vector3d(0, 0, 0.05), Eigen::Vector3d(0.06, 0.045, 0.05));
  const SurfaceSnapshot s = SampleShapeSnapshot(ellipsoid, MakeSphereGridTopology(12));
  const auto normals = PclNormals(s);
  const HandModel hand = MakeTriFingerHand();
  LocalGraspPlanner planner(hand);
  ASSERT_TRUE(planner.Initialize(s));
  const Rigid3d palm = planner.Result().palm.world_from_palm;
  const std::vector<int> a = planner.Result().grasp.indices();
  std::vector<int> b = a;
  b[0] = s.topology->neighbors[s.topology->neighbors[a[0]][1]][1];  // finger 0 two cells away
  const Grasp first = EvaluateGraspOnSurface(hand, palm, s, normals, a, {});
  const Grasp other = EvaluateGraspOnSurface(hand, palm, s, normals, b, {});
  const Grasp again = EvaluateGraspOnSurface(hand, palm, s, normals, a, {});
  ASSERT_TRUE(first.wrench.force_closure);
  EXPECT_EQ(first.wrench.epsilon_l1, again.wrench.epsilon_l1);
  EXPECT_EQ(first.wrench.torque_scale, other.wrench.torque_scale);
  EXPECT_NEAR(first.wrench.torque_scale, ellipsoid.MaxRadius(), 1e-3);  // the object's largest radius (sampled)
  // The per-grasp rule gives a's epsilon a different scale than b's.
  auto contact_scale = [&](const std::vector<int>& idx) {
    double scale = 0.0;
    for (int i : idx) scale = std::max(scale, (s.positions[i] - s.center).norm());
    return scale;
  };
  EXPECT_NE(contact_scale(a), contact_scale(b));
  // The planner's epsilon of its final grasp equals the stand-alone evaluation on that surface.
  const PlanRun run = PlanOnShape(ellipsoid, 12, 6);
  const SurfaceSnapshot& last = run.sequence.back();
  const Grasp alone = EvaluateGraspOnSurface(hand, run.result.palm.world_from_palm, last, PclNormals(last),
                                             run.result.grasp.indices(), {});
  EXPECT_NEAR(run.result.grasp.wrench.epsilon_l1, alone.wrench.epsilon_l1, 1e-9);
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

// 9^12 = 2.8e11 combinations per move: refused up front with a message, not a hang.
TEST(PlannerTest, AHandWithTooManyFingersIsRefusedUpFront) {
  try {
    LocalGraspPlanner planner(MakeSymmetricHand(12));
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("9^12"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("max_combinations_per_move"), std::string::npos) << e.what();
  }
  LocalPlannerOptions options;
  options.max_combinations_per_move = 1e12;  // raised on purpose: accepted
  EXPECT_NO_THROW(LocalGraspPlanner(MakeSymmetricHand(12), options));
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

// Objective ordering on hand-made grasps whose indices are worked by hand (quality_test.cpp):
//   A: equilateral on a circle of radius 1, D = 0, area 3 sqrt(3);
//   B: the right triangle x = 1, y = 1, x + y = -2, CEI 0, EEGI 20 deg, area 8;
//   C: A's contacts with normals tilted out of the plane by 10/20/30 deg: CEI 20, EEGI 0, area 3 sqrt(3).
// With Phi_CEI = Phi_EEGI = 30 deg: D_A = 0, D_B = D_C = 1/3; lambda = 1, so a_n = area / (3 sqrt(3)).
TEST(ObjectiveTest, OrderingOfHandMadeGraspsIsTheWorkedOne) {
  const auto polar = [](double degrees) { return Eigen::Vector3d(std::cos(degrees * (std::numbers::pi / 180.0)), std::sin(degrees * (std::numbers::pi / 180.0)), 0.0); };
  std::vector<Eigen::Vector3d> pa, na, pc, nc;
  const double angles[3] = {90.0, 210.0, 330.0}, tilts[3] = {10.0, 20.0, 30.0};
  for (int i = 0; i < 3; ++i) {
    pa.push_back(polar(angles[i]));
    na.push_back(polar(angles[i]));
    pc.push_back(polar(angles[i]));
    nc.push_back(std::cos(tilts[i] * (std::numbers::pi / 180.0)) * polar(angles[i]) + std::sin(tilts[i] * (std::numbers::pi / 180.0)) * Eigen::Vector3d::UnitZ());
  }
  const std::vector<Eigen::Vector3d> pb = {{1, 0, 0}, {0, 1, 0}, {-1, -1, 0}};
  const std::vector<Eigen::Vector3d> nb = {{1, 0, 0}, {0, 1, 0}, Eigen::Vector3d(-1, -1, 0).normalized()};
  const GraspGeometry a = EvaluateGraspGeometry(pa, na), b = EvaluateGraspGeometry(pb, nb), c = EvaluateGraspGeometry(pc, nc);
  LocalPlannerOptions o;
  o.max_cei_deg = 30.0;
  o.max_eegi_deg = 30.0;
  const double area_a = 3 * std::sqrt(3.0);
  EXPECT_NEAR(ForceDeviation(a, o), 0.0, 1e-12);
  EXPECT_NEAR(ForceDeviation(b, o), 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(ForceDeviation(c, o), 1.0 / 3.0, 1e-12);

  o.objective = PlannerObjective::kPaperArea;  // the largest prism: B (8 > 5.196)
  EXPECT_NEAR(ObjectiveScore(b, o, 1.0), 8.0, 1e-9);
  EXPECT_GT(ObjectiveScore(b, o, 1.0), ObjectiveScore(a, o, 1.0));
  EXPECT_NEAR(ObjectiveScore(c, o, 1.0), ObjectiveScore(a, o, 1.0), 1e-9);

  o.objective = PlannerObjective::kPenalized;  // B: 8 (1 - 1/3) = 5.333 > A: 5.196 > C: 3.464
  EXPECT_NEAR(ObjectiveScore(b, o, 1.0), 16.0 / 3.0, 1e-9);
  EXPECT_NEAR(ObjectiveScore(a, o, 1.0), area_a, 1e-9);
  EXPECT_NEAR(ObjectiveScore(c, o, 1.0), area_a * 2.0 / 3.0, 1e-9);

  // Margin 0.1: A: 0.1 > B: 0.1 * 8 / 5.196 - 1/3 = -0.179 > C: 0.1 - 1/3 = -0.233 (forces first,
  // then B's larger prism against C's at the same D).
  o.objective = PlannerObjective::kLexicographic;
  EXPECT_NEAR(ObjectiveScore(a, o, 1.0), 0.1, 1e-12);
  EXPECT_NEAR(ObjectiveScore(b, o, 1.0), 0.1 * 8.0 / area_a - 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(ObjectiveScore(c, o, 1.0), 0.1 - 1.0 / 3.0, 1e-12);
  EXPECT_GT(ObjectiveScore(a, o, 1.0), ObjectiveScore(b, o, 1.0));
  EXPECT_GT(ObjectiveScore(b, o, 1.0), ObjectiveScore(c, o, 1.0));
  // A margin of 1: B's prism (a_n 1.54 against 1) makes up for its D of 1/3: B first.
  o.lexicographic_margin = 1.0;
  EXPECT_GT(ObjectiveScore(b, o, 1.0), ObjectiveScore(a, o, 1.0));
  // The torque scale sets a_n: lambda = 2 quarters it.
  EXPECT_NEAR(ObjectiveScore(a, o, 2.0), 0.25, 1e-12);

  // BestByObjective picks the same, over acceptable grasps only.
  Grasp ga, gb;
  ga.acceptable = gb.acceptable = true;
  ga.score = ObjectiveScore(a, o, 1.0);
  gb.score = ObjectiveScore(b, o, 1.0);
  EXPECT_EQ(BestByObjective({&ga, &gb}, o), 1);
  gb.acceptable = false;
  EXPECT_EQ(BestByObjective({&ga, &gb}, o), 0);
}

TEST(GlobalSearchTest, FindsAGraspAtLeastAsGoodAsTheLocalOne) {
  const AnalyticShape ellipsoid = AnalyticShape::Ellipsoid(Eigen::Vector3d(0, 0, 0.05), Eigen::Vector3d(0.06, 0.045, 0.05));
  auto topology = MakeSphereGridTopology(10);
  const auto sequence = MakeCompressionSequence(SampleShapeSnapshot(ellipsoid, topology), 0.07, 6);
  for (PlannerObjective objective : {PlannerObjective::kLexicographic, PlannerObjective::kPaperArea}) {
    LocalPlannerOptions planner_options;
    planner_options.objective = objective;
    LocalGraspPlanner planner(MakeTriFingerHand(), planner_options);
    ASSERT_TRUE(planner.Initialize(sequence.front()));
    for (const auto& s : sequence) planner.Update(s);
    const PlannerResult& local = planner.Result();
    ASSERT_TRUE(local.grasp.acceptable);
    GlobalSearchOptions options;
    options.normal_tolerance_deg = 30;
    const GlobalSearchResult global =
        GlobalGraspSearch(planner.hand(), local.palm.world_from_palm, sequence.back(), planner.options(), options);
    ASSERT_TRUE(global.found) << global.message;
    EXPECT_EQ(global.method, "pruned exhaustive");  // 600 points: no decimation
    EXPECT_TRUE(global.best.acceptable);
    EXPECT_GE(global.best.score, local.grasp.score - 1e-9 * std::abs(local.grasp.score)) << ToString(objective);
    EXPECT_LE(global.best.geometry.cei_deg, 15.0);
    EXPECT_LE(global.best.geometry.eegi_deg, 10.0);
    long long sum = global.discarded.passed;
    for (long long c : global.discarded.by_reason) sum += c;
    EXPECT_EQ(sum, global.combinations_evaluated);
    // The same torque scale for both epsilons.
    EXPECT_EQ(global.best.wrench.torque_scale, local.torque_scale);
  }
}

TEST(GlobalSearchTest, FourFingersByThePrunedExhaustiveSearch) {
  const AnalyticShape ellipsoid = AnalyticShape::Ellipsoid(Eigen::Vector3d(0, 0, 0.05), Eigen::Vector3d(0.05, 0.05, 0.04));
  const SurfaceSnapshot s = SampleShapeSnapshot(ellipsoid, MakeSphereGridTopology(10));
  LocalGraspPlanner planner(MakeSymmetricHand(4));
  ASSERT_TRUE(planner.Initialize(s));
  const GlobalSearchResult global =
      GlobalGraspSearch(planner.hand(), planner.Result().palm.world_from_palm, s, planner.options());
  EXPECT_EQ(global.method, "pruned exhaustive");  // 600 points: no decimation
  ASSERT_EQ(global.reachable.size(), 4u);
  ASSERT_TRUE(global.found) << global.message;
  EXPECT_EQ(global.best.contacts.size(), 4u);
  EXPECT_TRUE(global.best.wrench.force_closure);
  long long sum = global.discarded.passed;
  for (long long c : global.discarded.by_reason) sum += c;
  EXPECT_EQ(sum, global.combinations_evaluated);
}

// A tiny hand-made surface: two points on each side face of a box (exact face normals, at
// uneven heights and lateral offsets, so that one combination is best). Brute force over all
// combinations of contacts for the four fingers, each evaluated on its own, is the truth;
// the search without decimation, keeping every passing combination, must find the same grasp.
TEST(GlobalSearchTest, FourFingersMatchBruteForceOnATinySurface) {
  const Eigen::Vector3d centre(0, 0, 0.05);
  const double half = 0.03;
  const std::array<Eigen::Vector3d, 4> face_normals = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                                        -Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitY()};
  const double heights[4][2] = {{-0.006, 0.009}, {-0.008, 0.007}, {-0.004, 0.010}, {-0.009, 0.006}};
  const double offsets[4][2] = {{0.004, -0.002}, {-0.003, 0.005}, {0.002, -0.004}, {-0.001, 0.003}};
  auto topology = std::make_shared<SurfaceTopology>();
  SurfaceSnapshot surface;
  surface.center = centre;
  surface.final = true;
  for (int f = 0; f < 4; ++f) {
    const Eigen::Vector3d lateral = Eigen::Vector3d::UnitZ().cross(face_normals[f]);
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector3d p =
          centre + half * face_normals[f] + offsets[f][k] * lateral + heights[f][k] * Eigen::Vector3d::UnitZ();
      surface.positions.push_back(p);
      surface.normals.push_back(face_normals[f]);
      surface.states.push_back(PointState::kFixed);
      topology->directions.push_back((p - centre).normalized());
      topology->neighbors.push_back({-1, -1, -1, -1, -1, -1, -1, -1});
    }
  }
  surface.topology = topology;
  const int n = static_cast<int>(surface.positions.size());

  const HandModel hand = MakeSymmetricHand(4);
  LocalPlannerOptions options;
  options.use_snapshot_normals = true;
  options.wrench.cone_edges = 4;  // the evaluations' force-closure tests (6-D hulls) are most of the time
  LocalGraspPlanner planner(hand, options);
  ASSERT_TRUE(planner.Initialize(surface));
  const Rigid3d palm = planner.Result().palm.world_from_palm;

  // Brute force: the best holding grasp by the objective, else the best acceptable one, over
  // every combination whose fingers all reach their points (the finger's IK from rest, as every
  // evaluation seeds it: the others fail as unreachable).
  std::array<std::vector<int>, 4> reached;
  for (int f = 0; f < 4; ++f)
    for (int i = 0; i < n; ++i)
      if (SolveFingerIk(hand.fingers[f], palm, surface.positions[i], hand.fingers[f].rest, options.ik).status !=
          IkStatus::kNotConverged)
        reached[f].push_back(i);
  std::vector<Grasp> all;
  for (int a : reached[0])
    for (int b : reached[1])
      for (int c : reached[2])
        for (int d : reached[3])
          all.push_back(EvaluateGraspOnSurface(hand, palm, surface, surface.normals, {a, b, c, d}, options));
  std::vector<const Grasp*> acceptable, holding;
  for (const Grasp& g : all) {
    if (g.acceptable) acceptable.push_back(&g);
    if (GraspHolds(g)) holding.push_back(&g);
  }
  ASSERT_GT(acceptable.size(), 1u);  // a choice to make
  const std::vector<const Grasp*>& pool = holding.empty() ? acceptable : holding;
  const Grasp* truth = pool[BestByObjective(pool, options)];
  for (const Grasp* g : pool)  // one best (no tie for the search to break otherwise)
    if (g != truth) {
      ASSERT_LT(g->score, truth->score);
    }

  GlobalSearchOptions global_options;
  global_options.max_points = 0;
  global_options.refine_top = 1000000;
  const GlobalSearchResult global = GlobalGraspSearch(hand, palm, surface, planner.options(), global_options);
  ASSERT_TRUE(global.found) << global.message;
  EXPECT_EQ(global.method, "pruned exhaustive");
  EXPECT_EQ(global.searched_points, n);
  EXPECT_EQ(global.best.indices(), truth->indices());
  EXPECT_EQ(global.best.score, truth->score);
  EXPECT_EQ(GraspHolds(global.best), GraspHolds(*truth));
  // The pruning evaluates a subset of the combinations, and only acceptable ones pass.
  EXPECT_LE(global.combinations_evaluated, static_cast<long long>(all.size()));
  EXPECT_LE(global.discarded.passed, static_cast<long long>(acceptable.size()));
  EXPECT_GT(global.discarded.passed, 0);
}

}  // namespace
}  // namespace fvg
