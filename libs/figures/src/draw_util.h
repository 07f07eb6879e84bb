#pragma once
// Drawing helpers shared by the scene figures and the plots (internal).
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace fvg::figures_detail {

constexpr int kFont = 0;  // cv::FONT_HERSHEY_SIMPLEX
constexpr int kShift = 4; // sub-pixel bits for cv drawing (1/16 px)

// Pixel coordinates (double) as a fixed-point cv::Point for drawing with kShift.
cv::Point Fixed(double x, double y);

cv::Size TextSize(const std::string& text, double scale, int thickness, int* baseline = nullptr);
// Text whose bottom-left corner is at `origin`; with `halo`, drawn over a white outline so it stays
// readable over points and lines.
void DrawText(cv::Mat& image, const std::string& text, cv::Point origin, double scale,
              const cv::Scalar& color, int thickness = 1, bool halo = false);
// Text centred horizontally at x, with its baseline at y.
void DrawTextCentered(cv::Mat& image, const std::string& text, int x, int y, double scale,
                      const cv::Scalar& color, int thickness = 1);
// Text rotated by 90° (reading bottom-to-top), centred at (x, y): the y-axis label of a plot.
void DrawTextVertical(cv::Mat& image, const std::string& text, int x, int y, double scale,
                      const cv::Scalar& color);

struct LegendItem {
  std::string label;
  cv::Scalar color;
  bool line;  // a short line sample; false: a filled disc
};
// A framed legend box with its top-right corner at `top_right`.
void DrawLegend(cv::Mat& image, const std::vector<LegendItem>& items, cv::Point top_right,
                double scale = 0.45);

// A dashed line between two pixel positions.
void DrawDashedLine(cv::Mat& image, cv::Point2d a, cv::Point2d b, const cv::Scalar& color,
                    int thickness, double dash = 6.0, double gap = 4.0);

}  // namespace fvg::figures_detail
