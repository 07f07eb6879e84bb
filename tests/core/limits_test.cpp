#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <cstdlib>

#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/core/limits.h"
#include "fvg_test.h"

namespace fvg {
namespace {
namespace fs = std::filesystem;

constexpr Limit kTestLimit{"FVG_TEST_LIMIT_FOR_UNIT_TEST", "widgets", 1000.0};

TEST(Limits, DefaultEnvironmentOverrideAndMessage) {
  ::unsetenv(kTestLimit.env);
  EXPECT_EQ(kTestLimit.Value(), 1000.0);
  EXPECT_TRUE(kTestLimit.Allows(1000));
  EXPECT_FALSE(kTestLimit.Allows(1001));
  EXPECT_EQ(kTestLimit.Message(2000),
            "2000 widgets is above the limit of 1000 (set FVG_TEST_LIMIT_FOR_UNIT_TEST to raise it)");
  ::setenv(kTestLimit.env, "5e3", 1);
  EXPECT_EQ(kTestLimit.Value(), 5000.0);
  EXPECT_TRUE(kTestLimit.Allows(2000));
  ::setenv(kTestLimit.env, "lots", 1);
  EXPECT_THROW(kTestLimit.Value(), UsageError);
  ::unsetenv(kTestLimit.env);
}

TEST(Fs, OnlyRegularFilesAreRead) {
  testing::TempDir tmp;
  const fs::path fifo = tmp.path() / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto start = std::chrono::steady_clock::now();
  try {
    ReadFile(fifo);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("fifo: is not a regular file"), std::string::npos) << e.what();
  }
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));  // did not wait for a writer
  EXPECT_THROW(ReadFile("/dev/zero"), Error);
  EXPECT_THROW(ReadFile(tmp.path()), Error);
  // A file beyond the size limit is refused before it is read.
  WriteFileAtomic(tmp.path() / "big.txt", std::string(2000, 'x'));
  try {
    ReadFile(tmp.path() / "big.txt", kTestLimit);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("big.txt: 2000 widgets is above the limit of 1000"), std::string::npos)
        << e.what();
  }
}

TEST(Fs, ConfinedPathsAndPlainNames) {
  for (const char* ok : {"images/view_000.png", "a.png", "./a/b.png", "données/é.png"})
    EXPECT_TRUE(IsConfinedRelativePath(ok)) << ok;
  std::string why;
  for (const char* bad : {"", "../a.png", "images/../../a.png", "/etc/passwd", "a/..", "images/", "a/."}) {
    EXPECT_FALSE(IsConfinedRelativePath(bad, &why)) << bad;
    EXPECT_FALSE(why.empty());
  }
  EXPECT_FALSE(IsConfinedRelativePath(std::string("a\nb.png")));
  for (const char* ok : {"view_000", "r_0", "Ω", "a.b"}) EXPECT_TRUE(IsPlainFileName(ok)) << ok;
  for (const char* bad : {"", ".", "..", "a/b", "a\\b", "../x"}) EXPECT_FALSE(IsPlainFileName(bad)) << bad;
  EXPECT_FALSE(IsPlainFileName(std::string(201, 'a')));
  EXPECT_FALSE(IsPlainFileName(std::string("a\tb")));
}

TEST(Fs, LinkOrCopyFileLinksAndReplacesAtomically) {
  testing::TempDir tmp;
  WriteFileAtomic(tmp.path() / "src.png", "source");
  WriteFileAtomic(tmp.path() / "out" / "dst.png", "old");
  LinkOrCopyFile(tmp.path() / "src.png", tmp.path() / "out" / "dst.png");
  EXPECT_EQ(ReadFile(tmp.path() / "out" / "dst.png"), "source");
  EXPECT_EQ(fs::hard_link_count(tmp.path() / "src.png"), 2u);
  LinkOrCopyFile(tmp.path() / "src.png", tmp.path() / "copy" / "c.png", /*copy_only=*/true);
  EXPECT_EQ(fs::hard_link_count(tmp.path() / "copy" / "c.png"), 1u);
  EXPECT_THROW(LinkOrCopyFile(tmp.path() / "missing.png", tmp.path() / "x.png"), Error);
}

}  // namespace
}  // namespace fvg
