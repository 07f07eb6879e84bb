// Fuzz target: .npz archives (fvg::ReadNpz, libzip) and the DTU/IDR camera import planned from
// one (cameras_sphere.npz beside image_half_jpg/ and mask/).
#include "fuzz_import.h"
#include "fvg/import/npy.h"

namespace {
fvg::fuzz::ScratchCleanup cleanup;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fvg::fuzz;
  static const std::filesystem::path dir = [] {
    const auto d = ScratchDir() / "dtu";
    for (const char* file : {"image_half_jpg/000.jpg", "image_half_jpg/001.jpg", "mask/000.png", "mask/001.png"})
      WriteFile(d / file, "");
    return d;
  }();
  const auto file = WriteFile(dir / "cameras_sphere.npz", AsText(data, size));
  Reject([&] { fvg::ReadNpz(file); });
  RejectImportPlan(fvg::ImportFormat::kDtuNpz, dir, fvg::import_detail::PlanDtuNpz);
  return 0;
}
