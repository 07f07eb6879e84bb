#pragma once
// Drawing helpers shared by the scene figures and the plots (internal).
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace fvg::figures_detail {

class Canvas;

constexpr int kFont = 0;  // cv::FONT_HERSHEY_SIMPLEX
constexpr int kShift = 4; // sub-pixel bits for cv drawing (1/16 px)

// Pixel coordinates (double) as a fixed-point cv::Point for drawing with kShift.
cv::Point Fixed(double x, double y);

// Size of a text line in the Hershey font both outputs lay out with.
cv::Size TextSize(const std::string& text, double scale, int thickness = 1, int* baseline = nullptr);

struct LegendItem {
  std::string label;
  cv::Scalar color;
  bool line;  // a short line sample; false: a filled disc
};
constexpr double kLegendScale = 0.45;
// The size of the framed legend box for `items`.
cv::Size LegendSize(const std::vector<LegendItem>& items, double scale = kLegendScale);
// The framed legend box with its top-left corner at `top_left`.
void DrawLegend(Canvas& canvas, const std::vector<LegendItem>& items, cv::Point2d top_left,
                double scale = kLegendScale);

// Standard base64 (RFC 4648, with padding) of `size` bytes: images inside SVGs, geometry inside
// reports.
std::string Base64(const void* data, std::size_t size);

}  // namespace fvg::figures_detail
