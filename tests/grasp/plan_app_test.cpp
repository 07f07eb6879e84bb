#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "fvg/core/json.h"
#include "fvg/grasp/criteria.h"
#include "fvg/grasp/synthetic.h"
#include "fvg/grasp/trajectory.h"
#include "fvg/hand/hand.h"
#include "fvg/io/mesh_io.h"
#include "fvg/recon/surface_io.h"
#include "fvg_test.h"

namespace fvg {
namespace {

// A closed mesh of the smooth prism (its analytic surface sampled on a latitude-longitude grid
// about the centre: star-shaped, so radial sampling closes it).
TriangleMesh PrismMesh(const AnalyticShape& prism) {
  TriangleMesh mesh;
  const int rings = 60, sectors = 120;
  mesh.vertices.push_back(prism.center + prism.RadialDistance(-Eigen::Vector3d::UnitZ()) * -Eigen::Vector3d::UnitZ());
  for (int i = 1; i < rings; ++i)
    for (int j = 0; j < sectors; ++j) {
      const double t = M_PI * i / rings, p = 2 * M_PI * j / sectors;
      const Eigen::Vector3d d(std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), -std::cos(t));
      mesh.vertices.push_back(prism.center + prism.RadialDistance(d) * d);
    }
  mesh.vertices.push_back(prism.center + prism.RadialDistance(Eigen::Vector3d::UnitZ()) * Eigen::Vector3d::UnitZ());
  auto v = [&](int i, int j) { return 1 + (i - 1) * sectors + (j % sectors); };
  const int top = static_cast<int>(mesh.vertices.size()) - 1;
  for (int j = 0; j < sectors; ++j) mesh.faces.push_back({0, v(1, j + 1), v(1, j)});
  for (int i = 1; i + 1 < rings; ++i)
    for (int j = 0; j < sectors; ++j) {
      mesh.faces.push_back({v(i, j), v(i, j + 1), v(i + 1, j + 1)});
      mesh.faces.push_back({v(i, j), v(i + 1, j + 1), v(i + 1, j)});
    }
  for (int j = 0; j < sectors; ++j) mesh.faces.push_back({top, v(rings - 1, j), v(rings - 1, j + 1)});
  return mesh;
}

TEST(PlanAppTest, WritesGraspJsonForASmoothPrismSurface) {
  const auto app = testing::BinDir() / "fvg-plan";
  if (!std::filesystem::exists(app)) GTEST_SKIP() << "fvg-plan not built: " << app;
  testing::TempDir dir;
  const AnalyticShape prism = AnalyticShape::SmoothPrism(Eigen::Vector3d(0, 0, 0.06), 0.04, 0.02, 0.06);
  SurfaceSnapshot s = SampleShapeSnapshot(prism, MakeSphereGridTopology(16), true);
  WriteSurfacePly(dir.path() / "surface.ply", s);
  WriteJsonFile(dir.path() / "summary.json", Json{{"center", {0.0, 0.0, 0.06}}});
  const TriangleMesh truth = PrismMesh(prism);
  ASSERT_TRUE(truth.IsClosed());
  WriteMesh(dir.path() / "prism.ply", truth);
  const std::string command = app.string() + " --quiet --no-global-search --surface " + (dir.path() / "surface.ply").string() +
                              " --ground-truth " + (dir.path() / "prism.ply").string() + " --out " + (dir.path() / "plan").string();
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  const Json grasp = ReadJsonFile(dir.path() / "plan" / "grasp.json");
  for (const char* key : {"status", "contacts", "cei_deg", "eegi_deg", "prism_area", "epsilon_l1", "force_closure",
                          "objective", "criteria", "torque", "ground_truth"})
    EXPECT_TRUE(grasp.contains(key)) << key;
  EXPECT_EQ(grasp["objective"], "lexicographic");
  EXPECT_EQ(grasp["source"], "local");  // acceptable on the final surface: no restart
  EXPECT_FALSE(grasp.contains("restart"));
  ASSERT_GE(grasp["contacts"].size(), 3u);
  for (const auto& c : grasp["contacts"]) {
    EXPECT_EQ(c["position"].size(), 3u);
    EXPECT_EQ(c["normal"].size(), 3u);
    EXPECT_EQ(c["joints"].size(), 3u);
  }
  // Every criterion with its threshold and value; the grasp passed them all.
  EXPECT_EQ(grasp["criteria"].size(), static_cast<std::size_t>(kDiscardReasonCount));
  for (const auto& c : grasp["criteria"]) {
    if (c["enabled"].get<bool>()) {
      EXPECT_EQ(c["passed"], true) << c.dump();
    }
  }
  // The grid surface samples the prism exactly: the contacts lie on the mesh (to its faceting).
  EXPECT_LT(grasp["ground_truth"]["max_gap_mm"].get<double>(), 0.5);
  EXPECT_EQ(grasp["ground_truth"]["contacts_on_air"], 0);
  EXPECT_TRUE(grasp["ground_truth"]["force_closure"].get<bool>());
  EXPECT_EQ(grasp["ground_truth"]["torque_scale_m"], grasp["torque"]["scale_m"]);
  // Scored with the default hand's pads, closing from delta_f back; the nearest-point model beside it.
  EXPECT_EQ(grasp["ground_truth"]["model"], "pad_cast");
  EXPECT_DOUBLE_EQ(grasp["ground_truth"]["approach_distance_mm"].get<double>(), 1e3 * TrajectoryOptions{}.floating_distance);
  const HandModel hand = MakeTriFingerHand();
  for (std::size_t f = 0; f < grasp["ground_truth"]["contacts"].size(); ++f) {
    const Json& c = grasp["ground_truth"]["contacts"][f];
    EXPECT_EQ(c["cast"], "touches");
    EXPECT_DOUBLE_EQ(c["pad_radius_mm"].get<double>(), 1e3 * hand.fingers[f].link_radius);
    EXPECT_LT(c["nearest_gap_mm"].get<double>(), 0.5);
  }
  EXPECT_TRUE(grasp["ground_truth"]["nearest_point"]["force_closure"].get<bool>());
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "plan" / "trajectories.json"));
  const Json summary = ReadJsonFile(dir.path() / "plan" / "summary.json");
  EXPECT_TRUE(summary.contains("ground_truth"));
  // A missing surface: non-zero exit.
  const std::string bad = app.string() + " --quiet --surface " + (dir.path() / "missing.ply").string() + " --out " +
                          (dir.path() / "bad").string() + " 2>/dev/null";
  EXPECT_NE(std::system(bad.c_str()), 0);
  // A hand with 12 fingers (9^12 combinations per move): a one-line error and exit 1, not a hang.
  WriteJsonFile(dir.path() / "hand12.json", HandModelToJson(MakeSymmetricHand(12)));
  const std::string big = app.string() + " --quiet --no-global-search --surface " + (dir.path() / "surface.ply").string() +
                          " --hand " + (dir.path() / "hand12.json").string() + " --out " + (dir.path() / "big").string() +
                          " 2>" + (dir.path() / "big.err").string();
  const int code = std::system(big.c_str());
  EXPECT_TRUE(WIFEXITED(code) && WEXITSTATUS(code) == 1) << code;
  std::ifstream err(dir.path() / "big.err");
  const std::string message((std::istreambuf_iterator<char>(err)), std::istreambuf_iterator<char>());
  EXPECT_NE(message.find("9^12"), std::string::npos) << message;
}

}  // namespace
}  // namespace fvg
