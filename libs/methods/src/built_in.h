#pragma once
// Factories of the built-in reconstruction methods (registry.cpp lists them), one .cpp each.
#include <memory>

#include "fvg/hull/exact_hull.h"
#include "fvg/methods/reconstructor.h"
#include "fvg/recon/sphere_compression.h"

namespace fvg::methods {

std::unique_ptr<Reconstructor> MakeSphereCompression(CompressionMode mode);  // sphere_compression_method.cpp
std::unique_ptr<Reconstructor> MakeExactHull();                              // exact_hull_method.cpp
std::unique_ptr<Reconstructor> MakeVoxelCarving();                           // voxel_carving_method.cpp

// The box the hull methods cut: the cube around the input's region (or start sphere), raised
// to its support plane (exact_hull_method.cpp).
AxisBox HullBox(const ReconstructionInput& input);

}  // namespace fvg::methods
