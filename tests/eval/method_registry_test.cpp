// The reconstruction-method registry: a method added by one registration is run through the
// entry points of fvg-reconstruct (its --method and option flags, Start/Run) and fvg-eval
// (EvaluateDataset), and measured against an analytic truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "eval_inputs.h"
#include "fvg/core/error.h"
#include "fvg/eval/evaluation.h"
#include "fvg/methods/method_flags.h"
#include "fvg/methods/reconstructor.h"
#include "fvg_test.h"

namespace fvg {
namespace {

// The whole method: oriented points on the sphere of `sphere-scale` x the bounding radius around
// the bounding sphere's centre (a Fibonacci lattice, so no two points coincide).
class ScaledBoundingSphere : public Reconstructor {
 public:
  std::string Name() const override { return "scaled-bounding-sphere"; }
  std::string Description() const override { return "the bounding sphere, scaled (a test method)"; }
  std::vector<MethodOption> Options() const override {
    return {{"sphere-scale", "scaled-bounding-sphere: radius / bounding radius", scale_, {}, 0.0, 10.0},
            {"sphere-points", "scaled-bounding-sphere: points", points_, {}, 4.0, 1e6}};
  }
  ReconstructionResult Run(const ReconstructionInput& input) const override {
    ReconstructionResult r;
    r.method = Name();
    const double golden = M_PI * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < points_; ++i) {
      const double z = 1.0 - 2.0 * (i + 0.5) / points_, rho = std::sqrt(1.0 - z * z);
      const Eigen::Vector3d n(rho * std::cos(golden * i), rho * std::sin(golden * i), z);
      r.points.push_back(input.center + scale_ * input.radius * n);
      r.normals.push_back(n);
    }
    r.message = std::to_string(points_) + " points";
    r.details = {{"radius", scale_ * input.radius}};
    return r;
  }

 protected:
  void Set(const std::string& name, const Json& value) override {
    if (name == "sphere-scale") scale_ = value.get<double>();
    if (name == "sphere-points") points_ = value.get<int>();
  }
  bool Check(std::string* why) const override {
    if (scale_ > 0.0) return true;
    if (why) *why = "sphere-scale must be > 0";
    return false;
  }

 private:
  double scale_ = 1.0;
  int points_ = 2000;
};

void RegisterOnce() {
  static const bool registered = [] {
    RegisterReconstructor("scaled-bounding-sphere", [] { return std::make_unique<ScaledBoundingSphere>(); });
    return true;
  }();
  (void)registered;
}

TEST(MethodRegistry, BuiltInMethodsInOrder) {
  const std::vector<std::string> names = ReconstructorNames();
  ASSERT_GE(names.size(), 4u);
  EXPECT_EQ(std::vector<std::string>(names.begin(), names.begin() + 4),
            (std::vector<std::string>{"sphere", "sphere-paper", "exact-hull", "voxel"}));
  EXPECT_TRUE(MakeReconstructor("sphere")->GetTraits().progressive);
  EXPECT_TRUE(MakeReconstructor("exact-hull")->GetTraits().exact_visual_hull);
  EXPECT_FALSE(MakeReconstructor("voxel")->GetTraits().progressive);
  EXPECT_THROW(MakeReconstructor("marching-cubes"), UsageError);
  EXPECT_THROW(ParseMethodList("sphere,marching-cubes"), UsageError);
  EXPECT_THROW(ParseMethodList(","), UsageError);
  EXPECT_EQ(ParseMethodList("voxel,,sphere"), (std::vector<std::string>{"voxel", "sphere"}));
  // Options are checked where they are set, in the method's words.
  EXPECT_THROW(MakeReconstructor("voxel", {{"voxel-resolution", 2}}), Error);
  EXPECT_THROW(MakeReconstructor("exact-hull", {{"exact-hull-algorithm", "fastest"}}), Error);
  EXPECT_THROW(MakeReconstructor("sphere", {{"ns", "many"}}), Error);
  EXPECT_THROW(CheckMethodOptionNames({{"voxel-resolutoin", 64}}), UsageError);
  EXPECT_EQ(ToString(ReconstructionStatus::kOkFallback), "ok-fallback");
  EXPECT_FALSE(HasSurface(ReconstructionStatus::kSkipped));
}

TEST(MethodRegistry, NamesAndSharedOptionsMustAgree) {
  RegisterOnce();
  EXPECT_THROW(RegisterReconstructor("scaled-bounding-sphere", [] { return std::make_unique<ScaledBoundingSphere>(); }),
               Error);
  // An option named like another method's must have its type and default.
  struct OtherThreads : ScaledBoundingSphere {
    std::string Name() const override { return "other-threads"; }
    std::vector<MethodOption> Options() const override { return {{"threads", "threads", 4}}; }
  };
  EXPECT_THROW(RegisterReconstructor("other-threads", [] { return std::make_unique<OtherThreads>(); }), Error);
  EXPECT_FALSE(HasReconstructor("other-threads"));
}

// fvg-reconstruct's path: the method and its options from the command line, then Run.
TEST(MethodRegistry, AddedMethodRunsFromTheCommandLine) {
  RegisterOnce();
  CLI::App app("test");
  std::string method = "sphere";
  MethodFlags flags;
  AddMethodOption(app, method);
  flags.Add(app);
  std::vector<std::string> args{"--sphere-points", "500", "--sphere-scale", "0.5", "--method", "scaled-bounding-sphere"};
  std::reverse(args.begin(), args.end());  // CLI11 parses a reversed vector
  ASSERT_NO_THROW(app.parse(args));
  EXPECT_EQ(method, "scaled-bounding-sphere");

  const std::unique_ptr<Reconstructor> m = MakeReconstructor(method, flags.Values());
  ReconstructionInput input;
  input.center = Eigen::Vector3d(0.1, -0.2, 0.3);
  input.radius = 0.08;
  EXPECT_EQ(m->Start(input), nullptr);  // not progressive: Run
  const ReconstructionResult r = m->Run(input);
  ASSERT_EQ(r.points.size(), 500u);
  for (const Eigen::Vector3d& p : r.points) EXPECT_NEAR((p - input.center).norm(), 0.04, 1e-12);
  // The other methods' flags keep their defaults.
  EXPECT_EQ(flags.Values().at("ns"), 6000);
  EXPECT_THROW(MakeReconstructor(method, {{"sphere-scale", -1.0}}), Error);
  EXPECT_THROW(app.parse(std::vector<std::string>{"no-such-method", "--method"}), CLI::ValidationError);
}

// fvg-eval's path: the method by name in EvaluateDataset, measured against the analytic sphere.
// Scaled to the true radius (0.05 of the bounding 0.08) its points lie on the sphere, and the
// truth (level-4 icosphere, chords within 0.2 mm of the sphere) within 0.2 mm of them; 1 mm
// larger, every point is 1 mm from it.
TEST(MethodRegistry, AddedMethodIsMeasuredByEval) {
  RegisterOnce();
  const Eigen::Vector3d c(0.0, 0.0, 0.05);
  const double radius = 0.05;
  const EvalInputs in = SphereEvalInputs("sphere", testing::Stations(c, 0.4, 4, 4, 160, 120, 200.0), c, radius, true);
  for (const double offset : {0.0, 0.001}) {
    EvalOptions o;
    o.methods = {"scaled-bounding-sphere"};
    o.folds = 2;
    o.grasp = false;
    o.method_options = {{"sphere-scale", (radius + offset) / in.radius}};
    const std::vector<MethodEvaluation> rows = EvaluateDataset(in, o);
    ASSERT_EQ(rows.size(), 1u);
    const Json& m = rows[0].metrics;
    ASSERT_EQ(m.at("status"), "ok") << rows[0].result.message;
    EXPECT_EQ(m.at("points"), 2000);
    EXPECT_NEAR(m.at("acc_mean").get<double>(), offset, 2e-4) << offset;
    EXPECT_NEAR(m.at("acc_max").get<double>(), offset, 2e-4) << offset;
    // The truth's facet normals lean from the radial direction by up to ~2 deg (level 4).
    EXPECT_LT(m.at("normal_err_mean_deg").get<double>(), 2.0);
    EXPECT_NEAR(m.at("details").at("radius").get<double>(), radius + offset, 1e-12);
    EXPECT_TRUE(m.contains("sil_iou_kfold"));  // re-run on each fold's views
  }
}

}  // namespace
}  // namespace fvg
