// Fuzz target: COLMAP binary models (cameras.bin, images.bin; the colmap import's planning
// phase). The input is a little-endian uint32 n, then n bytes of cameras.bin, then images.bin.
#include <cstring>

#include "fuzz_import.h"

namespace {
fvg::fuzz::ScratchCleanup cleanup;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fvg::fuzz;
  static const std::filesystem::path dir = [] {
    const auto d = ScratchDir() / "colmap_binary";
    for (const char* file : {"images/a.png", "images/b.png", "images/sub/c.png"}) WriteFile(d / file, "");
    return d;
  }();
  std::uint32_t cameras_size = 0;
  if (size >= sizeof cameras_size) std::memcpy(&cameras_size, data, sizeof cameras_size);
  const std::string_view rest = size >= sizeof cameras_size ? AsText(data + sizeof cameras_size, size - sizeof cameras_size)
                                                            : std::string_view();
  const std::size_t split = std::min<std::size_t>(cameras_size, rest.size());
  WriteFile(dir / "cameras.bin", rest.substr(0, split));
  WriteFile(dir / "images.bin", rest.substr(split));
  RejectImportPlan(fvg::ImportFormat::kColmap, dir, fvg::import_detail::PlanColmap);
  return 0;
}
