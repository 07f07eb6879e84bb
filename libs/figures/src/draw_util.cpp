#include "draw_util.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "canvas.h"

namespace fvg::figures_detail {

cv::Point Fixed(double x, double y) {
  return {static_cast<int>(std::lround(x * (1 << kShift))),
          static_cast<int>(std::lround(y * (1 << kShift)))};
}

cv::Size TextSize(const std::string& text, double scale, int thickness, int* baseline) {
  int base = 0;
  const cv::Size size = cv::getTextSize(text, kFont, scale, thickness, &base);
  if (baseline) *baseline = base;
  return size;
}

namespace {
constexpr int kSample = 22, kPad = 6;
int LineHeight(const std::vector<LegendItem>& items, double scale, int* text_width) {
  int line_h = 0, text_w = 0;
  for (const auto& item : items) {
    int baseline = 0;
    const cv::Size s = TextSize(item.label, scale, 1, &baseline);
    line_h = std::max(line_h, s.height + baseline + 4);
    text_w = std::max(text_w, s.width);
  }
  if (text_width) *text_width = text_w;
  return line_h;
}
}  // namespace

cv::Size LegendSize(const std::vector<LegendItem>& items, double scale) {
  if (items.empty()) return {0, 0};
  int text_w = 0;
  const int line_h = LineHeight(items, scale, &text_w);
  return {kPad * 3 + kSample + text_w, kPad * 2 + line_h * static_cast<int>(items.size())};
}

void DrawLegend(Canvas& canvas, const std::vector<LegendItem>& items, cv::Point2d top_left, double scale) {
  if (items.empty()) return;
  const cv::Size size = LegendSize(items, scale);
  const int line_h = LineHeight(items, scale, nullptr);
  const cv::Rect2d box(top_left, cv::Size2d(size));
  canvas.FillRect(box, cv::Scalar::all(255), 0.85);
  canvas.StrokeRect(box, cv::Scalar(120, 120, 120), 1);
  for (std::size_t i = 0; i < items.size(); ++i) {
    const double cy = box.y + kPad + line_h * static_cast<double>(i) + line_h / 2.0;
    const double x0 = box.x + kPad;
    if (items[i].line) {
      canvas.Line({x0, cy}, {x0 + kSample, cy}, items[i].color, 2);
    } else {
      canvas.Disc({x0 + kSample / 2.0, cy}, 4, items[i].color);
    }
    const cv::Size s = TextSize(items[i].label, scale, 1);
    canvas.Text(items[i].label, {x0 + kSample + kPad, cy + s.height / 2.0}, scale, cv::Scalar(30, 30, 30));
  }
}

std::string Base64(const void* data, std::size_t size) {
  static const char* kTable = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* bytes = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  for (std::size_t i = 0; i < size; i += 3) {
    const unsigned v = (bytes[i] << 16) | ((i + 1 < size ? bytes[i + 1] : 0) << 8) | (i + 2 < size ? bytes[i + 2] : 0);
    out += kTable[(v >> 18) & 63];
    out += kTable[(v >> 12) & 63];
    out += i + 1 < size ? kTable[(v >> 6) & 63] : '=';
    out += i + 2 < size ? kTable[v & 63] : '=';
  }
  return out;
}

}  // namespace fvg::figures_detail
