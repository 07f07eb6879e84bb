// Fuzz target: Middlebury NAME_par.txt camera files (the middlebury import's planning phase).
#include <cstdio>

#include "fuzz_import.h"

namespace {
fvg::fuzz::ScratchCleanup cleanup;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fvg::fuzz;
  static const std::filesystem::path dir = [] {
    const auto d = ScratchDir() / "middlebury";
    for (int i = 1; i <= 4; ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "dinoSR%04d.png", i);
      WriteFile(d / name, "");
    }
    WriteFile(d / "a.png", "");
    return d;
  }();
  const auto file = WriteFile(dir / "fuzz_par.txt", AsText(data, size));
  RejectImportPlan(fvg::ImportFormat::kMiddlebury, file, fvg::import_detail::PlanMiddlebury);
  return 0;
}
