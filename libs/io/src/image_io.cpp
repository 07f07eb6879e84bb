#include "fvg/io/image_io.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>

#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/core/limits.h"

namespace fvg {
namespace fs = std::filesystem;

namespace {
std::uint32_t BigEndian(const unsigned char* p, int bytes) {
  std::uint32_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | p[i];
  return v;
}

// What a PNG or JPEG header declares: the size, and the most pixels a file of its length can
// really hold (deflate expands at most ~1032:1; a JPEG needs at least one bit per 8x8 block and
// component). 0 x 0 when the format is another or the header is cut short: the decoder's own
// checks then apply.
struct HeaderInfo {
  std::uint32_t width = 0, height = 0;
  double max_raw_bytes = 0;  // decoded bytes (PNG) or pixels (JPEG) the file's length can hold
  double raw_bytes = 0;      // what the header declares, in the same unit
};

HeaderInfo ReadHeader(const std::string& bytes) {
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
  const std::size_t n = bytes.size();
  HeaderInfo info;
  if (n >= 26 && std::memcmp(b, "\x89PNG\r\n\x1a\n", 8) == 0 && std::memcmp(b + 12, "IHDR", 4) == 0) {
    info.width = BigEndian(b + 16, 4);
    info.height = BigEndian(b + 20, 4);
    const int depth = b[24], colour = b[25];
    const int channels = colour == 2 ? 3 : colour == 4 ? 2 : colour == 6 ? 4 : 1;
    info.raw_bytes = static_cast<double>(info.height) * (1.0 + std::ceil(static_cast<double>(info.width) * channels * depth / 8.0));
    info.max_raw_bytes = 1100.0 * static_cast<double>(n) + 1e6;
    return info;
  }
  if (n >= 4 && b[0] == 0xFF && b[1] == 0xD8) {
    std::size_t i = 2;
    while (i + 4 <= n) {
      if (b[i] != 0xFF) return {};
      const unsigned char marker = b[i + 1];
      if (marker == 0xFF) {  // fill byte
        ++i;
        continue;
      }
      if (marker == 0xD8 || marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) {  // no length
        i += 2;
        continue;
      }
      const std::uint32_t length = BigEndian(b + i + 2, 2);
      const bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
      if (sof) {
        if (i + 9 > n) return {};
        info.height = BigEndian(b + i + 5, 2);
        info.width = BigEndian(b + i + 7, 2);
        info.raw_bytes = static_cast<double>(info.width) * info.height;
        info.max_raw_bytes = 4096.0 * static_cast<double>(n) + 1e6;
        return info;
      }
      if (marker == 0xDA || length < 2) return {};  // scan data before any frame header
      i += 2 + length;
    }
  }
  return {};
}

// Decodes an image file (regular files only) whose header is within limits::kImagePixels and
// consistent with the file's length, so that no decoder allocates for a size the file cannot hold.
cv::Mat DecodeImageFile(const fs::path& path, int flags) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(path.string() + ": image not found");
  const std::string bytes = ReadFile(path);
  // (OpenCV's decoder asserts on an empty buffer)
  if (bytes.empty()) throw Error(path.string() + ": empty file (not an image)");
  const HeaderInfo header = ReadHeader(bytes);
  const double pixels = static_cast<double>(header.width) * header.height;
  const std::string size = std::to_string(header.width) + "x" + std::to_string(header.height);
  if (!limits::kImagePixels.Allows(pixels))
    throw Error(path.string() + ": image header says " + size + ": " + limits::kImagePixels.Message(pixels));
  if (header.raw_bytes > header.max_raw_bytes)
    throw Error(path.string() + ": image header says " + size + ", more than a file of " + std::to_string(bytes.size()) +
                " bytes can hold (truncated or corrupt)");
  cv::Mat img = NameFailures(path.string(), [&] {
    return cv::imdecode(cv::Mat(1, static_cast<int>(std::min<std::size_t>(bytes.size(), INT32_MAX)), CV_8U,
                                const_cast<char*>(bytes.data())),
                        flags);
  });
  if (img.empty()) throw Error(path.string() + ": cannot decode image (corrupt or unsupported format)");
  return img;
}

cv::Mat ReadWithFlags(const fs::path& path, int flags) {
  cv::Mat img = DecodeImageFile(path, flags);
  if (img.depth() != CV_8U) {
    // 16-bit PNGs and the like: scale to 8 bits.
    double max_value = img.depth() == CV_16U ? 65535.0 : 1.0;
    img.convertTo(img, CV_8U, 255.0 / max_value);
  }
  return img;
}

void CheckSize(const cv::Mat& img, const CameraIntrinsics& cam, const fs::path& path, const std::string& what) {
  if (img.cols != cam.width || img.rows != cam.height)
    throw Error(path.string() + ": " + what + " is " + std::to_string(img.cols) + "x" + std::to_string(img.rows) +
                " but its camera is " + std::to_string(cam.width) + "x" + std::to_string(cam.height));
}
}  // namespace

cv::Mat ReadImage(const fs::path& path, bool grayscale) {
  return ReadWithFlags(path, grayscale ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
}

cv::Mat ReadImageUnchanged(const fs::path& path) { return ReadWithFlags(path, cv::IMREAD_UNCHANGED); }

cv::Mat ReadImageAnyDepth(const fs::path& path) { return DecodeImageFile(path, cv::IMREAD_UNCHANGED); }

cv::Mat ReadMask(const fs::path& path) {
  cv::Mat m = ReadWithFlags(path, cv::IMREAD_UNCHANGED);
  if (m.channels() > 1) {
    std::vector<cv::Mat> ch;
    cv::split(m, ch);
    cv::Mat mx = ch[0];
    // RGBA: alpha is the mask when the colour channels are all zero would be ambiguous; a mask
    // file is any-non-zero-is-object over all channels.
    for (std::size_t i = 1; i < ch.size(); ++i) cv::max(mx, ch[i], mx);
    m = mx;
  }
  cv::Mat out;
  cv::compare(m, 0, out, cv::CMP_GT);  // 0/255
  return out;
}

cv::Mat ReadViewMask(const Dataset& ds, std::size_t i) {
  Require(ds.HasMask(i), (ds.root / "dataset.json").string() + ": view " + ds.views[i].name + " has no mask");
  const fs::path p = ds.MaskPath(i);
  cv::Mat m = ReadMask(p);
  CheckSize(m, ds.views[i].camera, p, "mask");
  return m;
}

cv::Mat ReadViewImage(const Dataset& ds, std::size_t i) {
  const fs::path p = ds.ImagePath(i);
  cv::Mat img = ReadImage(p);
  CheckSize(img, ds.views[i].camera, p, "image");
  return img;
}

void WriteImageAtomic(const fs::path& path, const cv::Mat& image) {
  Require(!image.empty(), path.string() + ": refusing to write an empty image");
  std::string ext = path.extension().string();
  if (ext.empty()) throw Error(path.string() + ": image file name needs an extension (.png, .jpg)");
  std::vector<uchar> buffer;
  if (!cv::imencode(ext, image, buffer)) throw Error(path.string() + ": cannot encode image as " + ext);
  WriteFileAtomic(path, std::string_view(reinterpret_cast<const char*>(buffer.data()), buffer.size()));
}

}  // namespace fvg
