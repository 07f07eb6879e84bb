// Fuzz target: hand description files (fvg::ReadHandModel). A hand that reads has finite
// fingertips at its rest configuration.
#include <cmath>

#include "fuzz_support.h"
#include "fvg/hand/hand.h"
#include "fvg/hand/kinematics.h"

namespace {
fvg::fuzz::ScratchCleanup cleanup;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fvg::fuzz;
  const auto file = WriteFile(ScratchDir() / "hand.json", AsText(data, size));
  Reject([&] {
    const fvg::HandModel hand = fvg::ReadHandModel(file);
    for (const auto& finger : hand.fingers) {
      const Eigen::Vector3d tip = fvg::FingertipPosition(finger, fvg::Rigid3d(), finger.rest);
      if (!tip.allFinite()) __builtin_trap();
    }
  });
  return 0;
}
