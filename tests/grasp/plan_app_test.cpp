#include <gtest/gtest.h>

#include <cstdlib>

#include "fvg/core/json.h"
#include "fvg/grasp/synthetic.h"
#include "fvg/recon/surface_io.h"
#include "fvg_test.h"

namespace fvg {
namespace {

TEST(PlanAppTest, WritesGraspJsonForASmoothPrismSurface) {
  const auto app = testing::BinDir() / "fvg-plan";
  if (!std::filesystem::exists(app)) GTEST_SKIP() << "fvg-plan not built: " << app;
  testing::TempDir dir;
  const AnalyticShape prism = AnalyticShape::SmoothPrism(Eigen::Vector3d(0, 0, 0.06), 0.04, 0.02, 0.06);
  SurfaceSnapshot s = SampleShapeSnapshot(prism, MakeSphereGridTopology(16), true);
  WriteSurfacePly(dir.path() / "surface.ply", s);
  WriteJsonFile(dir.path() / "summary.json", Json{{"center", {0.0, 0.0, 0.06}}});
  const std::string command = app.string() + " --quiet --no-global-search --surface " + (dir.path() / "surface.ply").string() + " --out " +
                              (dir.path() / "plan").string();
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  const Json grasp = ReadJsonFile(dir.path() / "plan" / "grasp.json");
  for (const char* key : {"status", "contacts", "cei_deg", "eegi_deg", "prism_area", "epsilon_l1", "force_closure"})
    EXPECT_TRUE(grasp.contains(key)) << key;
  ASSERT_GE(grasp["contacts"].size(), 3u);
  for (const auto& c : grasp["contacts"]) {
    EXPECT_EQ(c["position"].size(), 3u);
    EXPECT_EQ(c["normal"].size(), 3u);
    EXPECT_EQ(c["joints"].size(), 3u);
  }
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "plan" / "trajectories.json"));
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "plan" / "summary.json"));
  // A missing surface: non-zero exit.
  const std::string bad = app.string() + " --quiet --surface " + (dir.path() / "missing.ply").string() + " --out " +
                          (dir.path() / "bad").string() + " 2>/dev/null";
  EXPECT_NE(std::system(bad.c_str()), 0);
}

}  // namespace
}  // namespace fvg
