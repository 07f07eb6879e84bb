// Fuzz target: one .npy array (fvg::ParseNpy). A parsed array holds exactly the shape's count.
#include "fuzz_support.h"
#include "fvg/import/npy.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fvg::fuzz;
  Reject([&] {
    const fvg::NpyArray array = fvg::ParseNpy(AsText(data, size), "fuzz.npy");
    std::size_t count = 1;
    for (std::size_t d : array.shape) count *= d;
    if (count != array.data.size()) __builtin_trap();
  });
  return 0;
}
