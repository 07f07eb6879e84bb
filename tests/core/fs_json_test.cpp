#include <gtest/gtest.h>

#include <fstream>

#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/core/json.h"
#include "fvg_test.h"

namespace fvg {
namespace {
namespace fs = std::filesystem;

std::size_t CountFiles(const fs::path& dir) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) (void)e, ++n;
  return n;
}

TEST(Fs, AtomicWriteLeavesOnlyTheFinalFile) {
  testing::TempDir tmp;
  WriteFileAtomic(tmp.path() / "a.txt", "hello");
  EXPECT_EQ(ReadFile(tmp.path() / "a.txt"), "hello");
  WriteFileAtomic(tmp.path() / "a.txt", "replaced");
  EXPECT_EQ(ReadFile(tmp.path() / "a.txt"), "replaced");
  EXPECT_EQ(CountFiles(tmp.path()), 1u);
}

TEST(Fs, FailedWriteLeavesNothingBehind) {
  testing::TempDir tmp;
  EXPECT_THROW(WriteAtomically(tmp.path() / "out.ply",
                               [](const fs::path& p) {
                                 std::ofstream(p) << "partial";
                                 throw Error("simulated failure");
                               }),
               Error);
  EXPECT_EQ(CountFiles(tmp.path()), 0u);
  EXPECT_THROW(ReadFile(tmp.path() / "missing.txt"), Error);
}

TEST(Json, ReportsLineOfSyntaxError) {
  testing::TempDir tmp;
  WriteFileAtomic(tmp.path() / "bad.json", "{\n  \"a\": 1,\n  \"b\": ]\n}\n");
  try {
    ReadJsonFile(tmp.path() / "bad.json");
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("bad.json:3"), std::string::npos) << msg;
  }
}

TEST(Json, PoseRoundTripAndChecks) {
  const Rigid3d pose(Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(0, 1, 1).normalized())), {1, 2, 3});
  const Json j = {{"p", ToJson(pose)}};
  const Rigid3d back = RequirePose(j, "p", "test");
  EXPECT_LT(back.rotation.angularDistance(pose.rotation), 1e-15);
  EXPECT_EQ(back.translation, pose.translation);
  const Json not_unit = {{"p", {{"rotation_wxyz", {1, 1, 0, 0}}, {"translation", {0, 0, 0}}}}};
  EXPECT_THROW(RequirePose(not_unit, "p", "test"), Error);
  const Json nan = Json::parse(R"({"p": {"rotation_wxyz": [1, 0, 0, 0], "translation": [0, null, 0]}})");
  EXPECT_THROW(RequirePose(nan, "p", "test"), Error);
  EXPECT_THROW(RequireKey(Json::object(), "missing", "test"), Error);
}

}  // namespace
}  // namespace fvg
