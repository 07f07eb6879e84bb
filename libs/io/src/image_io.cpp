#include "fvg/io/image_io.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "fvg/core/error.h"
#include "fvg/core/fs.h"

namespace fvg {
namespace fs = std::filesystem;

namespace {
cv::Mat ReadWithFlags(const fs::path& path, int flags) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(path.string() + ": image not found");
  cv::Mat img = cv::imread(path.string(), flags);
  if (img.empty()) throw Error(path.string() + ": cannot decode image (corrupt or unsupported format)");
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
