// Fuzz target: triangle meshes through fvg::ReadMesh (CGAL's readers; OFF our own), one binary per format:
// FVG_FUZZ_MESH_EXT is ".ply", ".obj", ".off" or ".stl". A mesh that reads has every face index
// in range (checked here by using them).
#include "fuzz_support.h"
#include "fvg/io/mesh_io.h"

#ifndef FVG_FUZZ_MESH_EXT
#error "define FVG_FUZZ_MESH_EXT"
#endif

namespace {
fvg::fuzz::ScratchCleanup cleanup;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fvg::fuzz;
  const auto file = WriteFile(ScratchDir() / ("mesh" FVG_FUZZ_MESH_EXT), AsText(data, size));
  Reject([&] {
    const fvg::TriangleMesh mesh = fvg::ReadMesh(file);
    for (const auto& f : mesh.faces)
      for (int v : f)
        if (v < 0 || static_cast<std::size_t>(v) >= mesh.vertices.size()) __builtin_trap();
    (void)mesh.CountNonManifoldOrBoundaryEdges();
    (void)mesh.SignedVolume();
  });
  return 0;
}
