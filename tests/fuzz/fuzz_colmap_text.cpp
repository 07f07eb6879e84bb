// Fuzz target: COLMAP text models (the colmap import's planning phase). The input is
// cameras.txt, a NUL byte, then images.txt.
#include "fuzz_import.h"

namespace {
fvg::fuzz::ScratchCleanup cleanup;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fvg::fuzz;
  static const std::filesystem::path dir = [] {
    const auto d = ScratchDir() / "colmap";
    for (const char* file : {"images/a.png", "images/b.png", "images/0001.jpg", "images/sub/c.png"})
      WriteFile(d / file, "");
    return d;
  }();
  const std::string_view text = AsText(data, size);
  const std::size_t split = text.find('\0');
  WriteFile(dir / "cameras.txt", text.substr(0, split));
  WriteFile(dir / "images.txt", split == std::string_view::npos ? std::string_view() : text.substr(split + 1));
  RejectImportPlan(fvg::ImportFormat::kColmap, dir, fvg::import_detail::PlanColmap);
  return 0;
}
