// Fuzz target: dataset.json (fvg::ReadDataset). A dataset that reads must also write and read
// back (DatasetToJson is its inverse).
#include "fuzz_support.h"
#include "fvg/io/dataset.h"

namespace {
fvg::fuzz::ScratchCleanup cleanup;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fvg::fuzz;
  static const std::filesystem::path dir = [] {
    const auto d = ScratchDir() / "dataset";
    for (const char* file : {"images/view_000.png", "images/view_001.png", "masks/view_000.png", "object.ply"})
      WriteFile(d / file, "");
    return d;
  }();
  WriteFile(dir / "dataset.json", AsText(data, size));
  Reject([&] { fvg::ReadDataset(dir, /*check_files=*/false); });
  Reject([&] {
    fvg::Dataset dataset = fvg::ReadDataset(dir, /*check_files=*/true);
    dataset.root = ScratchDir() / "rewritten";
    fvg::WriteDatasetJson(dataset);
    try {
      fvg::ReadDataset(dataset.root, false);
    } catch (const fvg::Error&) {
      __builtin_trap();  // what ReadDataset accepted, WriteDatasetJson wrote back unreadable
    }
  });
  return 0;
}
