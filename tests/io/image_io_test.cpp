#include <gtest/gtest.h>

#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/io/image_io.h"
#include "fvg_test.h"

namespace fvg {
namespace {
namespace fs = std::filesystem;

TEST(ImageIo, MaskFromColourAndAlphaIsAnyNonZero) {
  testing::TempDir tmp;
  cv::Mat rgba(4, 4, CV_8UC4, cv::Scalar(0, 0, 0, 0));
  rgba.at<cv::Vec4b>(1, 2) = {0, 0, 0, 7};    // alpha only
  rgba.at<cv::Vec4b>(3, 0) = {0, 200, 0, 0};  // colour only
  WriteImageAtomic(tmp.path() / "m.png", rgba);
  const cv::Mat m = ReadMask(tmp.path() / "m.png");
  ASSERT_EQ(m.type(), CV_8UC1);
  EXPECT_EQ(cv::countNonZero(m), 2);
  EXPECT_EQ(m.at<uchar>(1, 2), 255);
  EXPECT_EQ(m.at<uchar>(3, 0), 255);
}

TEST(ImageIo, ErrorsNameTheFile) {
  testing::TempDir tmp;
  WriteFileAtomic(tmp.path() / "corrupt.png", "not a png");
  try {
    ReadImage(tmp.path() / "corrupt.png");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("corrupt.png"), std::string::npos);
  }
  EXPECT_THROW(ReadImage(tmp.path() / "missing.png"), Error);
  EXPECT_THROW(WriteImageAtomic(tmp.path() / "empty.png", cv::Mat()), Error);
  WriteFileAtomic(tmp.path() / "zero.png", "");
  try {
    ReadMask(tmp.path() / "zero.png");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("zero.png: empty file (not an image)"), std::string::npos) << e.what();
  }
}

TEST(ImageIo, HeadersClaimingMoreThanTheFileHoldsAreRefusedBeforeDecoding) {
  testing::TempDir tmp;
  // Real encodings read back.
  cv::Mat image(40, 60, CV_8UC3, cv::Scalar(10, 200, 30));
  WriteImageAtomic(tmp.path() / "ok.png", image);
  WriteImageAtomic(tmp.path() / "ok.jpg", image);
  EXPECT_EQ(ReadImage(tmp.path() / "ok.png").cols, 60);
  EXPECT_EQ(ReadImage(tmp.path() / "ok.jpg").rows, 40);
  // The same files with the header's size raised to 16384 x 16384 (2^28 pixels, the limit).
  for (const char* name : {"ok.png", "ok.jpg"}) {
    std::string bytes = ReadFile(tmp.path() / name);
    if (bytes[0] == '\x89') {
      const char size[8] = {0, 0, 0x40, 0, 0, 0, 0x40, 0};
      bytes.replace(16, 8, size, 8);
    } else {
      const std::size_t sof = bytes.find("\xFF\xC0");
      ASSERT_NE(sof, std::string::npos);
      const char size[4] = {0x40, 0, 0x40, 0};
      bytes.replace(sof + 5, 4, size, 4);
    }
    const fs::path claims = tmp.path() / (std::string("claims-") + name);
    WriteFileAtomic(claims, bytes);
    try {
      ReadImage(claims);
      ADD_FAILURE() << name;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("image header says 16384x16384, more than a file of"), std::string::npos)
          << e.what();
    }
  }
  // Beyond the pixel limit whatever the file size.
  std::string png = ReadFile(tmp.path() / "ok.png");
  const char size[8] = {0, 1, 0, 0, 0, 1, 0, 0};  // 65536 x 65536
  png.replace(16, 8, size, 8);
  WriteFileAtomic(tmp.path() / "large.png", png);
  try {
    ReadMask(tmp.path() / "large.png");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("pixels in one image is above the limit"), std::string::npos) << e.what();
  }
}

TEST(ImageIo, OnlyRegularFilesAreRead) {
  testing::TempDir tmp;
  std::filesystem::create_symlink("/dev/zero", tmp.path() / "zero.png");
  try {
    ReadImage(tmp.path() / "zero.png");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("zero.png: is not a regular file"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace fvg
