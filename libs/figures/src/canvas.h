#pragma once
// What every figure draws on (internal): an OpenCV image (written as PNG) or an SVG document,
// through the same calls, so a figure is laid out once and written in both formats with the same
// geometry. Coordinates are pixels, (0, 0) the centre of the top-left pixel (OpenCV's
// convention). Push() opens a frame (a translated, clipped rectangle) so that one figure draws
// inside a panel of another, or a plot's data inside its axes; size() is the current frame's.
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace fvg::figures_detail {

enum class Anchor { kStart, kMiddle, kEnd };

class Canvas {
 public:
  virtual ~Canvas() = default;

  virtual cv::Size size() const = 0;
  virtual void Fill(const cv::Scalar& color) = 0;
  virtual void Line(cv::Point2d a, cv::Point2d b, const cv::Scalar& color, double thickness,
                    bool dashed = false) = 0;
  virtual void Polyline(const std::vector<cv::Point2d>& points, bool closed, const cv::Scalar& color,
                        double thickness) = 0;
  virtual void Disc(cv::Point2d center, double radius, const cv::Scalar& color) = 0;
  virtual void Ring(cv::Point2d center, double radius, const cv::Scalar& color, double thickness) = 0;
  // One pixel (points of size 0).
  virtual void Dot(cv::Point2d at, const cv::Scalar& color) = 0;
  virtual void FillRect(const cv::Rect2d& rect, const cv::Scalar& color, double opacity = 1.0) = 0;
  virtual void StrokeRect(const cv::Rect2d& rect, const cv::Scalar& color, double thickness) = 0;
  virtual void FillPolygon(const std::vector<cv::Point2d>& points, const cv::Scalar& color) = 0;
  // Text with its baseline at origin.y, anchored at origin.x. `vertical` text reads bottom to top
  // and is centred on `origin`. `halo` draws a white outline under it so it stays readable over
  // data. `scale` is OpenCV's Hershey font scale; layout uses TextSize() for both outputs.
  virtual void Text(const std::string& text, cv::Point2d origin, double scale, const cv::Scalar& color,
                    Anchor anchor = Anchor::kStart, bool halo = false, bool vertical = false) = 0;
  // A raster image (BGR) scaled into `where` (photos inside tiled figures).
  virtual void Image(const cv::Mat& bgr, const cv::Rect2d& where) = 0;

  // A frame at `origin` (in the current frame's coordinates) of `size`, clipped to it.
  virtual void Push(cv::Point2d origin, cv::Size size) = 0;
  virtual void Pop() = 0;
};

// Draws into `image` (CV_8UC3, allocated and kept alive by the caller).
std::unique_ptr<Canvas> MakeRasterCanvas(cv::Mat* image);

// Collects an SVG document of the given size; Finish() returns the whole file.
class SvgCanvas : public Canvas {
 public:
  explicit SvgCanvas(cv::Size size);
  ~SvgCanvas() override;
  std::string Finish();

  cv::Size size() const override;
  void Fill(const cv::Scalar& color) override;
  void Line(cv::Point2d a, cv::Point2d b, const cv::Scalar& color, double thickness, bool dashed) override;
  void Polyline(const std::vector<cv::Point2d>& points, bool closed, const cv::Scalar& color,
                double thickness) override;
  void Disc(cv::Point2d center, double radius, const cv::Scalar& color) override;
  void Ring(cv::Point2d center, double radius, const cv::Scalar& color, double thickness) override;
  void Dot(cv::Point2d at, const cv::Scalar& color) override;
  void FillRect(const cv::Rect2d& rect, const cv::Scalar& color, double opacity) override;
  void StrokeRect(const cv::Rect2d& rect, const cv::Scalar& color, double thickness) override;
  void FillPolygon(const std::vector<cv::Point2d>& points, const cv::Scalar& color) override;
  void Text(const std::string& text, cv::Point2d origin, double scale, const cv::Scalar& color, Anchor anchor,
            bool halo, bool vertical) override;
  void Image(const cv::Mat& bgr, const cv::Rect2d& where) override;
  void Push(cv::Point2d origin, cv::Size size) override;
  void Pop() override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fvg::figures_detail
