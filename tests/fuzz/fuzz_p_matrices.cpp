// Fuzz target: 3x4 projection matrices (the p-matrices import's planning phase), both layouts:
// the input as a list file ("NAME p11 ... p34" lines) and as one NAME.txt matrix file in a folder.
#include "fuzz_import.h"

namespace {
fvg::fuzz::ScratchCleanup cleanup;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fvg::fuzz;
  static const std::filesystem::path dir = [] {
    const auto d = ScratchDir() / "pmatrices";
    for (const char* file : {"list/images/a.png", "list/images/b.jpg", "folder/images/view.png"}) WriteFile(d / file, "");
    return d;
  }();
  const auto list = WriteFile(dir / "list" / "cameras.txt", AsText(data, size));
  WriteFile(dir / "folder" / "view.txt", AsText(data, size));
  for (const auto& input : {list, dir / "folder"}) {
    RejectImportPlan(fvg::ImportFormat::kPMatrices, input, fvg::import_detail::PlanPMatrices);
  }
  return 0;
}
