// Fuzz target: images and masks (PNG, JPEG and whatever else OpenCV decodes) through
// fvg::ReadMask, fvg::ReadImage and fvg::ReadImageAnyDepth. A mask that reads is 0/255.
#include <opencv2/core.hpp>

#include "fuzz_support.h"
#include "fvg/io/image_io.h"

namespace {
fvg::fuzz::ScratchCleanup cleanup;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fvg::fuzz;
  const auto file = WriteFile(ScratchDir() / "mask.png", AsText(data, size));
  Reject([&] {
    const cv::Mat mask = fvg::ReadMask(file);
    if (mask.type() != CV_8UC1) __builtin_trap();
    if (cv::countNonZero(mask) != cv::countNonZero(mask == 255)) __builtin_trap();
  });
  Reject([&] { fvg::ReadImage(file); });
  Reject([&] { fvg::ReadImage(file, /*grayscale=*/true); });
  Reject([&] { fvg::ReadImageAnyDepth(file); });
  return 0;
}
