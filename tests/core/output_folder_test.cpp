#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/core/json.h"
#include "fvg/core/output_folder.h"
#include "fvg_test.h"

namespace fvg {
namespace {
namespace fs = std::filesystem;

// Names in `dir` (not recursive), sorted.
std::vector<std::string> Entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(OutputFolder, AppearsOnlyWhenCommitted) {
  testing::TempDir tmp;
  const fs::path out = tmp.path() / "out";
  {
    OutputFolder folder(out, "fvg-test");
    EXPECT_EQ(folder.path().parent_path(), tmp.path());
    WriteFileAtomic(folder.path() / "a.txt", "a");
    WriteFileAtomic(folder.path() / "sub" / "b.txt", "b");
    EXPECT_FALSE(fs::exists(out));
    folder.Commit();
  }
  EXPECT_EQ(ReadFile(out / "a.txt"), "a");
  EXPECT_EQ(ReadFile(out / "sub" / "b.txt"), "b");
  const Json manifest = ReadJsonFile(out / OutputFolder::kManifestName);
  EXPECT_EQ(manifest["apps"]["fvg-test"], Json({"a.txt", "sub/b.txt"}));
  EXPECT_EQ(Entries(tmp.path()), std::vector<std::string>{"out"});  // no temporary left
}

TEST(OutputFolder, AFailedRunLeavesTheFolderAsItWas) {
  testing::TempDir tmp;
  const fs::path out = tmp.path() / "out";
  WriteFileAtomic(out / "dataset.json", "old");
  {
    OutputFolder folder(out, "fvg-test");
    WriteFileAtomic(folder.path() / "dataset.json", "new, half done");
    // not committed: an exception unwinds past it
  }
  EXPECT_EQ(ReadFile(out / "dataset.json"), "old");
  EXPECT_EQ(Entries(out), std::vector<std::string>{"dataset.json"});
  EXPECT_EQ(Entries(tmp.path()), std::vector<std::string>{"out"});
}

TEST(OutputFolder, ReplacesTheSameAppsOutputsAndKeepsTheRest) {
  testing::TempDir tmp;
  const fs::path out = tmp.path() / "out";
  {
    OutputFolder first(out, "fvg-a");
    WriteFileAtomic(first.path() / "grasp.json", "1");
    WriteFileAtomic(first.path() / "figures" / "grasp.png", "1");
    first.Commit();
  }
  WriteFileAtomic(out / "notes.txt", "mine");
  {
    OutputFolder second(out, "fvg-a");
    WriteFileAtomic(second.path() / "grasp.json", "2");
    second.Commit();
  }
  EXPECT_EQ(ReadFile(out / "grasp.json"), "2");
  EXPECT_FALSE(fs::exists(out / "figures" / "grasp.png"));  // stale output of the earlier run
  EXPECT_EQ(ReadFile(out / "notes.txt"), "mine");            // not an output: kept
  {
    OutputFolder other(out, "fvg-b");
    WriteFileAtomic(other.path() / "surface.ply", "b");
    other.Commit();
  }
  EXPECT_EQ(ReadFile(out / "grasp.json"), "2");  // another app's output stays
  const Json manifest = ReadJsonFile(out / OutputFolder::kManifestName);
  EXPECT_EQ(manifest["apps"]["fvg-a"], Json({"grasp.json"}));
  EXPECT_EQ(manifest["apps"]["fvg-b"], Json({"surface.ply"}));
}

TEST(OutputFolder, TheOutputMayBeTheInput) {
  testing::TempDir tmp;
  const fs::path ds = tmp.path() / "ds";
  WriteFileAtomic(ds / "images" / "v.png", "image");
  WriteFileAtomic(ds / "masks" / "v.png", "old mask");
  struct stat before;
  ASSERT_EQ(::stat((ds / "images" / "v.png").c_str(), &before), 0);
  {
    OutputFolder folder(ds, "fvg-silhouettes");
    // The input is read from the untouched folder while the new one is written.
    EXPECT_EQ(ReadFile(ds / "masks" / "v.png"), "old mask");
    WriteFileAtomic(folder.path() / "masks" / "v.png", "new mask");
    folder.Commit();
  }
  EXPECT_EQ(ReadFile(ds / "masks" / "v.png"), "new mask");
  EXPECT_EQ(ReadFile(ds / "images" / "v.png"), "image");
  struct stat after;
  ASSERT_EQ(::stat((ds / "images" / "v.png").c_str(), &after), 0);
  EXPECT_EQ(before.st_ino, after.st_ino);  // carried over as a hard link, not rewritten
}

TEST(OutputFolder, TemporaryFoldersOfKilledRunsAreRemoved) {
  testing::TempDir tmp;
  const fs::path out = tmp.path() / "out";
  // A process id that cannot be running (beyond pid_max on Linux).
  const fs::path abandoned = tmp.path() / ".out.fvg-tmp-999999999-0-1";
  WriteFileAtomic(abandoned / "half.png", "x");
  const fs::path alive = tmp.path() / (".out.fvg-tmp-" + std::to_string(::getpid()) + "-77-1");
  fs::create_directories(alive);
  {
    OutputFolder folder(out, "fvg-test");
    EXPECT_FALSE(fs::exists(abandoned));
    EXPECT_TRUE(fs::exists(alive));  // a running process's: left alone
  }
  fs::remove_all(alive);
}

TEST(OutputFolder, RefusesWhatCannotBeAFolder) {
  testing::TempDir tmp;
  WriteFileAtomic(tmp.path() / "file", "x");
  EXPECT_THROW(OutputFolder(tmp.path() / "file", "fvg-test"), Error);
  EXPECT_THROW(OutputFolder("", "fvg-test"), Error);
  EXPECT_THROW(OutputFolder("/", "fvg-test"), Error);
}

TEST(OutputFolder, TheWorkingFolderIsUpdatedInPlace) {
  testing::TempDir tmp;
  const fs::path out = tmp.path() / "out";
  WriteFileAtomic(out / "keep.txt", "k");
  const fs::path cwd = fs::current_path();
  fs::current_path(out);
  {
    OutputFolder folder(".", "fvg-test");
    EXPECT_EQ(folder.path().parent_path(), out);  // hidden inside: the folder is not exchanged
    WriteFileAtomic(folder.path() / "new.txt", "n");
    folder.Commit();
  }
  fs::current_path(cwd);
  EXPECT_EQ(ReadFile(out / "new.txt"), "n");
  EXPECT_EQ(ReadFile(out / "keep.txt"), "k");
  EXPECT_EQ(Entries(out), (std::vector<std::string>{OutputFolder::kManifestName, "keep.txt", "new.txt"}));
}

}  // namespace
}  // namespace fvg
