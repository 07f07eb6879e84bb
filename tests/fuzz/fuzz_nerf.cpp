// Fuzz target: NeRF transforms_<split>.json (the nerf import's planning phase).
#include "fuzz_import.h"

namespace {
fvg::fuzz::ScratchCleanup cleanup;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fvg::fuzz;
  static const std::filesystem::path dir = [] {
    const auto d = ScratchDir() / "nerf";
    for (const char* file : {"train/r_0.png", "train/r_1.png", "train/r_2.png"}) WriteFile(d / file, "");
    return d;
  }();
  const auto file = WriteFile(dir / "transforms_train.json", AsText(data, size));
  RejectImportPlan(fvg::ImportFormat::kNerf, file, fvg::import_detail::PlanNerf);
  return 0;
}
