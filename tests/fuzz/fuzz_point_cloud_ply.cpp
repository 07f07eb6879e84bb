// Fuzz target: point-cloud PLY (fvg::ReadPointCloudPly) and the grid surface built from it
// (fvg::ReadSurfacePly: grid_index / grid_resolution / state properties), as fvg-plan reads them.
#include "fuzz_support.h"
#include "fvg/io/mesh_io.h"
#include "fvg/recon/surface_io.h"

namespace {
fvg::fuzz::ScratchCleanup cleanup;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fvg::fuzz;
  const auto file = WriteFile(ScratchDir() / "surface.ply", AsText(data, size));
  Reject([&] {
    const fvg::PointCloud cloud = fvg::ReadPointCloudPly(file);
    for (const auto& [name, values] : cloud.int_properties)
      if (values.size() != cloud.size()) __builtin_trap();
  });
  Reject([&] { fvg::ReadSurfacePly(file); });
  return 0;
}
