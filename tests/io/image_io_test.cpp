#include <gtest/gtest.h>

#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/io/image_io.h"
#include "fvg_test.h"

namespace fvg {
namespace {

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
}

}  // namespace
}  // namespace fvg
