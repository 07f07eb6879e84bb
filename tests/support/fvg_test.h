#pragma once
// Test support: where the shared real datasets are, skipping when they are absent, and
// per-test temporary folders (tests never write into ../shared/datasets).
#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <string>

namespace fvg::testing {

inline std::filesystem::path SharedDatasets() { return FVG_SHARED_DATASETS; }
inline std::filesystem::path SourceDatasets() { return FVG_SOURCE_DATASETS; }
inline std::filesystem::path BinDir() { return FVG_BIN_DIR; }

// A fresh folder under the system temp dir, removed when the object goes out of scope.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("fvg-test-" + std::to_string(rd()) + "-" + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace fvg::testing

// Skips the current test with a message when a shared dataset path is absent.
#define FVG_REQUIRE_SHARED(relative_path)                                                  \
  do {                                                                                     \
    const auto fvg_shared_path__ = ::fvg::testing::SharedDatasets() / (relative_path);     \
    if (!std::filesystem::exists(fvg_shared_path__)) {                                     \
      GTEST_SKIP() << "shared dataset not found: " << fvg_shared_path__.string()           \
                   << " (tests that need ../shared/datasets skip without it)";             \
    }                                                                                      \
  } while (0)
