#pragma once
// Shared by the fuzz targets (one LLVMFuzzerTestOneInput per reader). The readers take file
// paths, so a target writes its input into a per-process scratch folder first (in /dev/shm when
// there). Rejecting input with fvg::Error is the contract; any other exception escapes and is a
// finding (libFuzzer reports the uncaught exception), as are crashes and sanitizer reports.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "fvg/core/error.h"

namespace fvg::fuzz {

inline const std::filesystem::path& ScratchDir() {
  static const std::filesystem::path dir = [] {
    std::error_code ec;
    const std::filesystem::path base =
        std::filesystem::is_directory("/dev/shm", ec) ? std::filesystem::path("/dev/shm") : std::filesystem::temp_directory_path();
    std::filesystem::path d = base / ("fvg-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

// Removes the scratch folder when the process ends.
struct ScratchCleanup {
  ~ScratchCleanup() {
    std::error_code ec;
    std::filesystem::remove_all(ScratchDir(), ec);
  }
};

inline std::filesystem::path WriteFile(const std::filesystem::path& path, std::string_view contents) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
  return path;
}

inline std::string_view AsText(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// Runs a reader on fuzzed input: fvg::Error is how bad input is rejected; anything else escapes.
template <typename Read>
void Reject(Read&& read) {
  try {
    read();
  } catch (const fvg::Error&) {
  }
}

}  // namespace fvg::fuzz
