#pragma once
// Image and mask IO with OpenCV, with errors that name the file.
#include <filesystem>
#include <opencv2/core.hpp>

#include "fvg/io/dataset.h"

namespace fvg {

// Reads an image as 8-bit BGR (or grayscale with `grayscale`). Throws fvg::Error naming the file.
cv::Mat ReadImage(const std::filesystem::path& path, bool grayscale = false);
// Reads an image keeping its channels (e.g. RGBA for alpha masks), 8-bit.
cv::Mat ReadImageUnchanged(const std::filesystem::path& path);
// Reads an image as stored: its channels and depth (8/16-bit, float).
cv::Mat ReadImageAnyDepth(const std::filesystem::path& path);
// Every reader: regular files only; a PNG or JPEG whose header claims more than
// limits::kImagePixels pixels is refused before it is decoded.
// Reads a mask as CV_8UC1 with 0 = background and 255 = object (any non-zero input is object;
// colour masks use their maximum channel). Throws when unreadable.
cv::Mat ReadMask(const std::filesystem::path& path);
// Mask of view i, checked against the view's camera size ("mask of another size" error).
cv::Mat ReadViewMask(const Dataset& dataset, std::size_t i);
// Image of view i (BGR), checked against the camera size.
cv::Mat ReadViewImage(const Dataset& dataset, std::size_t i);
// Writes PNG/JPEG/... atomically (encoded in memory by extension, then renamed into place).
void WriteImageAtomic(const std::filesystem::path& path, const cv::Mat& image);

}  // namespace fvg
