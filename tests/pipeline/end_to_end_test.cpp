// End to end (RunPipeline, what fvg-run does) on the analytic sphere and the smooth prism:
// render -> centring -> silhouettes -> centre -> reconstruction || planning, small images,
// ns ~ 1500. Truth: the shapes' known geometry (sphere radius 0.05 at (0, 0, 0.05); prism half
// side 0.04, rounded vertical edges of radius 0.015, height 0.12).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/grasp/synthetic.h"
#include "fvg/methods/reconstructor.h"
#include "fvg/pipeline/pipeline.h"
#include "fvg/sim/render_dataset.h"
#include "fvg_test.h"

namespace fvg {
namespace {

PipelineOptions SmallRun(const std::string& object, ExecutionMode mode) {
  PipelineOptions options;
  options.object = object;
  options.intrinsics = DefaultIntrinsics(240, 180, 300.0);
  options.method_options["ns"] = 1500;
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
  // The latency: the critical path's parts, each inside its stage's wall time, summing to it.
  const LatencyBreakdown& l = r.latency;
  auto stage_ms = [&](const std::string& name) {
    for (const auto& s : r.stages)
      if (s.stage == name) return s.ms;
    ADD_FAILURE() << "no stage " << name;
    return 0.0;
  };
  EXPECT_GT(l.silhouettes_ms, 0.0);
  EXPECT_LE(l.silhouettes_ms, stage_ms("silhouettes"));
  EXPECT_GT(l.setup_ms, 0.0);
  EXPECT_LE(l.setup_ms, stage_ms("center"));
  EXPECT_GT(l.planning_ms, l.reconstruction_ms);
  EXPECT_GT(l.planner_final_update_ms, 0.0);
  EXPECT_LE(l.planner_initialize_ms + l.planner_final_update_ms, l.planning_ms);
  EXPECT_LE(l.planning_ms, stage_ms("reconstruction_and_planning"));
  EXPECT_DOUBLE_EQ(r.summary.at("latency_ms").get<double>(), l.silhouettes_ms + l.setup_ms + l.planning_ms);
  EXPECT_LT(r.summary.at("latency_ms").get<double>(), r.total_ms);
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
  ASSERT_EQ(t.contacts.size(), r.hand.fingers.size());
  for (std::size_t f = 0; f < t.contacts.size(); ++f) {  // the hand's pads cast onto the prism
    EXPECT_EQ(t.contacts[f].pad_radius, r.hand.fingers[f].link_radius);
    EXPECT_EQ(t.contacts[f].cast, PadCast::kTouches);
  }
  ASSERT_TRUE(r.summary["grasp"].contains("ground_truth"));
  EXPECT_EQ(r.summary["grasp"]["ground_truth"]["model"], "pad_cast");
}

// A method the pipeline has only through the registry: a spherical front shrinking from the
// start sphere onto the sphere of radius `front-radius` around the input's centre, in
// `front-steps` steps (MakeCompressionSequence: steps + 1 snapshots), every point fixed once the front reaches it.
class ShrinkingFrontRun : public ProgressiveReconstruction {
 public:
  ShrinkingFrontRun(const ReconstructionInput& input, double radius, int steps)
      : surface_radius_(radius),
        sequence_(MakeCompressionSequence(
            SampleShapeSnapshot(AnalyticShape::Sphere(input.center, radius), MakeSphereGridTopology(16), true),
            input.radius, steps)) {}
  bool Done() const override { return next_ == sequence_.size(); }
  void Step() override { next_ = std::min(next_ + 1, sequence_.size()); }
  std::shared_ptr<const SurfaceSnapshot> Snapshot() const override {
    return std::make_shared<SurfaceSnapshot>(sequence_[std::max<std::size_t>(next_, 1) - 1]);
  }
  Progress Now() const override { return {next_, sequence_.size(), "front", "snapshots"}; }
  ReconstructionResult Finish() override {
    ReconstructionResult r;
    r.method = "shrinking-front";
    r.snapshot = Snapshot();
    r.points = r.snapshot->positions;
    r.message = "front at " + std::to_string(surface_radius_) + " m";
    r.details = {{"front_radius", surface_radius_}};
    return r;
  }

 private:
  double surface_radius_;
  std::vector<SurfaceSnapshot> sequence_;
  std::size_t next_ = 1;  // snapshots shown so far (the full sphere from the start)
};

class ShrinkingFront : public Reconstructor {
 public:
  std::string Name() const override { return "shrinking-front"; }
  std::string Description() const override { return "a sphere front shrinking onto a given radius (a test method)"; }
  Traits GetTraits() const override {
    Traits t;
    t.progressive = true;
    return t;
  }
  std::vector<MethodOption> Options() const override {
    return {{"front-radius", "shrinking-front: final radius (m)", radius_, {}, 0.0, 1.0},
            {"front-steps", "shrinking-front: steps of the front", steps_, {}, 1.0, 100.0}};
  }
  ReconstructionResult Run(const ReconstructionInput& input) const override {
    ShrinkingFrontRun run(input, radius_, steps_);
    while (!run.Done()) run.Step();
    return run.Finish();
  }
  std::unique_ptr<ProgressiveReconstruction> Start(const ReconstructionInput& input) const override {
    return std::make_unique<ShrinkingFrontRun>(input, radius_, steps_);
  }

 protected:
  void Set(const std::string& name, const Json& value) override {
    if (name == "front-radius") radius_ = value.get<double>();
    if (name == "front-steps") steps_ = value.get<int>();
  }
  bool Check(std::string* why) const override {
    if (radius_ > 0.0) return true;
    if (why) *why = "front-radius must be > 0";
    return false;
  }

 private:
  double radius_ = 0.05;
  int steps_ = 12;
};

// fvg-run's path takes its method from the registry: one registered in this test runs end to
// end, the planner follows its snapshots, and the grasp lies on its surface (the sphere of 4 cm
// around the centre the set-up found, inside the rendered 5 cm sphere).
TEST(EndToEnd, AMethodAddedToTheRegistryRunsEndToEnd) {
  static const bool registered = [] {
    RegisterReconstructor("shrinking-front", [] { return std::make_unique<ShrinkingFront>(); });
    return true;
  }();
  ASSERT_TRUE(registered);
  PipelineOptions options = SmallRun("sphere", ExecutionMode::kLockStep);
  options.method = "shrinking-front";
  options.method_options = {{"front-radius", 0.04}, {"front-steps", 10}};
  const PipelineResult r = RunPipeline(options);
  EXPECT_EQ(r.run.reconstruction.method, "shrinking-front");
  EXPECT_EQ(r.run.stats.snapshots_published, 11);  // the start sphere and 10 steps
  EXPECT_EQ(r.run.stats.planner_updates, 11);      // lock-step: the planner sees every snapshot
  ASSERT_EQ(r.run.planner.grasp.contacts.size(), 3u);
  for (const auto& c : r.run.planner.grasp.contacts)
    EXPECT_NEAR((c.position - r.center).norm(), 0.04, 1e-9) << c.position.transpose();
  EXPECT_TRUE(r.run.planner.grasp.wrench.force_closure);
  EXPECT_EQ(r.summary.at("method"), "shrinking-front");
  EXPECT_EQ(r.summary.at("planning").at("reconstruction").at("front_radius"), 0.04);

  // A method that does not grow its surface step by step is refused before anything runs.
  options.method = "voxel";
  options.method_options = Json::object();
  std::string why;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("step by step"), std::string::npos) << why;
  options.method = "sphere";
  options.method_options = {{"nss", 1000}};  // misspelt
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("nss"), std::string::npos) << why;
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

// The accuracy section: with the true mesh known (the simulated sphere, then the rendered
// dataset whose dataset.json names object.ply), summary.json and report.html hold the final
// surface's distances to it. Truth: the analytic sphere (radius 0.05 at (0, 0, 0.05)): a fixed
// point p is | |p - c| - R | from the sphere, and the tessellated mesh differs from the sphere by
// at most its largest sagitta; completeness from uniform (Fibonacci) points of the sphere to
// their nearest fixed point, by brute force.
TEST(EndToEnd, AccuracyAgainstTheTrueMeshInSummaryAndReport) {
  testing::TempDir dir;
  PipelineOptions options = SmallRun("sphere", ExecutionMode::kLockStep);
  options.out_dir = dir.path() / "run";
  const PipelineResult r = RunPipeline(options);
  ASSERT_TRUE(r.ground_truth.has_value());
  ASSERT_TRUE(r.accuracy.has_value());
  const Eigen::Vector3d c(0, 0, 0.05);
  const double radius = 0.05;
  double sagitta = 0.0;
  for (const auto& f : r.ground_truth->faces) {
    const Eigen::Vector3d centroid = (r.ground_truth->vertices[f[0]] + r.ground_truth->vertices[f[1]] +
                                      r.ground_truth->vertices[f[2]]) / 3.0;
    sagitta = std::max(sagitta, radius - (centroid - c).norm());
  }
  ASSERT_LT(sagitta, 1e-3);
  std::vector<Eigen::Vector3d> fixed;
  std::vector<double> to_sphere;
  const SurfaceSnapshot& surface = *r.run.stats.final_snapshot;
  for (std::size_t i = 0; i < surface.positions.size(); ++i) {
    if (surface.states[i] != PointState::kFixed) continue;
    fixed.push_back(surface.positions[i]);
    to_sphere.push_back(std::abs((surface.positions[i] - c).norm() - radius));
  }
  ASSERT_GT(fixed.size(), 1000u);
  std::sort(to_sphere.begin(), to_sphere.end());
  double mean = 0.0;
  for (const double d : to_sphere) mean += d;
  mean /= to_sphere.size();
  const double median = to_sphere[to_sphere.size() / 2];
  const double tolerance_mm = 1e3 * sagitta + 1e-3;

  const Json summary = ReadJsonFile(options.out_dir / "summary.json");
  ASSERT_TRUE(summary.contains("accuracy"));
  const Json& a = summary.at("accuracy");
  EXPECT_EQ(a.at("points").get<std::size_t>(), fixed.size());
  const Json& acc = a.at("surface_to_truth_mm");
  EXPECT_EQ(acc.at("count").get<std::size_t>(), fixed.size());
  EXPECT_NEAR(acc.at("mean").get<double>(), 1e3 * mean, tolerance_mm);
  EXPECT_NEAR(acc.at("median").get<double>(), 1e3 * median, tolerance_mm);
  EXPECT_NEAR(acc.at("max").get<double>(), 1e3 * to_sphere.back(), tolerance_mm);
  EXPECT_GT(acc.at("max").get<double>(), acc.at("mean").get<double>());
  EXPECT_LT(acc.at("max").get<double>(), 10.0);  // the hull of 13 views bulges by millimetres, not centimetres

  // Completeness: uniform points of the sphere to the nearest fixed point.
  const int samples = 3000;
  double completeness = 0.0;
  for (int k = 0; k < samples; ++k) {
    const double z = 1.0 - (2.0 * k + 1.0) / samples, rho = std::sqrt(1.0 - z * z);
    const double phi = k * M_PI * (3.0 - std::sqrt(5.0));
    const Eigen::Vector3d q = c + radius * Eigen::Vector3d(rho * std::cos(phi), rho * std::sin(phi), z);
    double best = 1e9;
    for (const auto& p : fixed) best = std::min(best, (p - q).squaredNorm());
    completeness += std::sqrt(best);
  }
  completeness /= samples;
  const double completeness_mm = a.at("truth_to_surface_mm").at("mean").get<double>();
  EXPECT_NEAR(completeness_mm, 1e3 * completeness, 0.1 * 1e3 * completeness + tolerance_mm);
  ASSERT_EQ(a.at("fscore").size(), options.accuracy_tau_m.size());
  for (const Json& f : a.at("fscore")) {
    EXPECT_GE(f.at("recall").get<double>(), 0.0);
    EXPECT_LE(f.at("recall").get<double>(), 1.0);
  }
  // At 5 mm every point of the hull of a sphere is within reach of the truth.
  const Json& at5 = a.at("fscore").back();
  EXPECT_EQ(at5.at("tau_mm").get<double>(), 5.0);
  const double within_5mm =
      static_cast<double>(std::upper_bound(to_sphere.begin(), to_sphere.end(), 0.005 - sagitta) - to_sphere.begin()) /
      to_sphere.size();
  EXPECT_GE(at5.at("precision").get<double>(), within_5mm);

  const std::string html = ReadFile(options.out_dir / "report.html");
  EXPECT_NE(html.find("Accuracy against the ground truth"), std::string::npos);
  std::ostringstream mean_text;
  mean_text << std::fixed << std::setprecision(3) << acc.at("mean").get<double>();
  EXPECT_NE(html.find("<td>" + mean_text.str() + "</td>"), std::string::npos) << mean_text.str();

  // The same surface from the rendered dataset folder: its dataset.json names object.ply.
  PipelineOptions from_dataset = SmallRun("", ExecutionMode::kLockStep);
  from_dataset.dataset = options.out_dir / "dataset";
  from_dataset.out_dir = dir.path() / "from_dataset";
  const PipelineResult d = RunPipeline(from_dataset);
  ASSERT_TRUE(d.accuracy.has_value());
  EXPECT_NE(d.accuracy->truth.find("object.ply"), std::string::npos) << d.accuracy->truth;
  const Json ds = ReadJsonFile(from_dataset.out_dir / "summary.json");
  ASSERT_TRUE(ds.contains("accuracy"));
  EXPECT_LT(ds.at("accuracy").at("surface_to_truth_mm").at("mean").get<double>(), 5.0);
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
