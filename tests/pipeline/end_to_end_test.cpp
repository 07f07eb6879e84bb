// End to end (RunPipeline, what fvg-run does) on the analytic sphere and the smooth prism:
// render -> centring -> silhouettes -> centre -> reconstruction || planning, small images,
// ns ~ 1500. Truth: the shapes' known geometry (sphere radius 0.05 at (0, 0, 0.05); prism half
// side 0.04, rounded vertical edges of radius 0.015, height 0.12).
#include <gtest/gtest.h>

#include <cmath>

#include "fvg/core/error.h"
#include "fvg/pipeline/pipeline.h"
#include "fvg/sim/render_dataset.h"
#include "fvg_test.h"

namespace fvg {
namespace {

PipelineOptions SmallRun(const std::string& object, ExecutionMode mode) {
  PipelineOptions options;
  options.object = object;
  options.intrinsics = DefaultIntrinsics(240, 180, 300.0);
  options.compression.ns = 1500;
  options.mode = mode;
  options.figures = false;
  options.progress = false;
  return options;
}

void ExpectWithinThresholds(const PipelineResult& r) {
  const auto& g = r.run.planner.grasp;
  EXPECT_EQ(r.run.planner.status, PlannerStatus::kConverged) << r.run.planner.message;
  EXPECT_TRUE(g.acceptable) << g.RejectionName();
  EXPECT_LE(g.geometry.cei_deg, 15.0);
  EXPECT_LE(g.geometry.eegi_deg, 10.0);
  EXPECT_GT(g.geometry.prism_area, 0.0);
  EXPECT_TRUE(g.wrench.force_closure);
  ASSERT_EQ(g.contacts.size(), 3u);
}

TEST(EndToEnd, SphereLockStep) {
  const PipelineResult r = RunPipeline(SmallRun("sphere", ExecutionMode::kLockStep));
  ASSERT_TRUE(r.centering.has_value());
  EXPECT_TRUE(r.centering->Converged());
  EXPECT_EQ(r.dataset.views.size(), 13u);
  // Centre of mass from the silhouettes: the sphere's centre.
  EXPECT_LT((r.center - Eigen::Vector3d(0, 0, 0.05)).norm(), 3e-3);
  ExpectWithinThresholds(r);
  // The contacts lie on the sphere, in (nearly) a horizontal plane through its centre.
  for (const auto& c : r.run.planner.grasp.contacts) {
    EXPECT_NEAR((c.position - Eigen::Vector3d(0, 0, 0.05)).norm(), 0.05, 0.004) << c.position.transpose();
    EXPECT_NEAR(c.position.z(), 0.05, 0.02);
  }
  // Stage timing is recorded for every stage.
  EXPECT_GE(r.stages.size(), 6u);
  EXPECT_GT(r.total_ms, 0.0);
  EXPECT_TRUE(r.summary.contains("stage_ms"));
}

// The default objective on the smooth prism, end to end; the grasp is also scored on the rendered
// mesh. (No contact layout is asserted: see PlannerTest.PaperLayoutIsNotTheAreaOptimum.)
TEST(EndToEnd, SmoothPrismLockStepGraspHoldsOnTheObject) {
  const PipelineResult r = RunPipeline(SmallRun("smooth-prism", ExecutionMode::kLockStep));
  ExpectWithinThresholds(r);
  for (const auto& c : r.run.planner.grasp.contacts) {
    EXPECT_GT(c.position.z(), 0.01);
    EXPECT_LT(c.position.z(), 0.115);
  }
  ASSERT_TRUE(r.grasp_truth.has_value());
  const GroundTruthScore& t = *r.grasp_truth;
  EXPECT_TRUE(t.wrench.force_closure);
  EXPECT_LT(t.max_gap, 0.005) << "largest contact gap to the prism " << t.max_gap;
  EXPECT_EQ(t.wrench.torque_scale, r.run.planner.torque_scale);
  ASSERT_TRUE(r.summary["grasp"].contains("ground_truth"));
}

TEST(EndToEnd, ThreadedCompletesAndPassesTheThresholds) {
  PipelineOptions options = SmallRun("sphere", ExecutionMode::kThreaded);
  options.compare_modes = true;  // also lock-step on the same input
  const PipelineResult r = RunPipeline(options);
  ExpectWithinThresholds(r);
  EXPECT_TRUE(r.run.stats.final_snapshot->final);
  EXPECT_EQ(r.run.stats.planner_snapshot_iterations.back(), r.run.stats.reconstruction_iterations);
  ASSERT_TRUE(r.other_run.has_value());
  EXPECT_EQ(r.other_run->mode, ExecutionMode::kLockStep);
  ASSERT_TRUE(r.summary.contains("mode_comparison"));
  EXPECT_LE(r.other_run->planner.grasp.geometry.cei_deg, 15.0);
}

TEST(EndToEnd, WritesEveryOutput) {
  testing::TempDir dir;
  PipelineOptions options = SmallRun("sphere", ExecutionMode::kLockStep);
  options.out_dir = dir.path() / "run";
  options.figures = true;
  options.figure_width = 480;
  options.figure_height = 360;
  const PipelineResult r = RunPipeline(options);
  for (const char* file : {"dataset/dataset.json", "silhouettes/dataset.json", "surface.ply", "grasp.json",
                           "trajectories.json", "report.html", "summary.json", "centring.json",
                           "figures/stations.png", "figures/reconstruction_steps.png", "figures/grasp.png",
                           "figures/indices.png", "figures/centring.png", "figures/stage_times.png"})
    EXPECT_TRUE(std::filesystem::exists(options.out_dir / file)) << file;
  const Json grasp = ReadJsonFile(options.out_dir / "grasp.json");
  for (const char* key : {"status", "contacts", "cei_deg", "eegi_deg", "prism_area", "epsilon_l1", "force_closure",
                          "objective", "criteria", "torque", "ground_truth"})
    EXPECT_TRUE(grasp.contains(key)) << key;
  EXPECT_EQ(grasp["objective"], "lexicographic");
  EXPECT_GT(grasp["torque"]["scale_m"].get<double>(), 0.0);
  const Json summary = ReadJsonFile(options.out_dir / "summary.json");
  EXPECT_GT(summary.at("total_ms").get<double>(), 0.0);
  EXPECT_TRUE(summary.at("stage_ms").contains("reconstruction_and_planning"));
}

TEST(EndToEnd, MissingDatasetIsAClearError) {
  PipelineOptions options;
  options.dataset = "/nonexistent/fvg/dataset";
  options.progress = false;
  try {
    RunPipeline(options);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/fvg/dataset"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace fvg
