#include "draw_util.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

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

void DrawText(cv::Mat& image, const std::string& text, cv::Point origin, double scale,
              const cv::Scalar& color, int thickness, bool halo) {
  if (text.empty()) return;
  if (halo) {
    cv::putText(image, text, origin, kFont, scale, cv::Scalar(255, 255, 255), thickness + 3,
                cv::LINE_AA);
  }
  cv::putText(image, text, origin, kFont, scale, color, thickness, cv::LINE_AA);
}

void DrawTextCentered(cv::Mat& image, const std::string& text, int x, int y, double scale,
                      const cv::Scalar& color, int thickness) {
  const cv::Size size = TextSize(text, scale, thickness);
  DrawText(image, text, {x - size.width / 2, y}, scale, color, thickness);
}

void DrawTextVertical(cv::Mat& image, const std::string& text, int x, int y, double scale,
                      const cv::Scalar& color) {
  if (text.empty()) return;
  int baseline = 0;
  const cv::Size size = TextSize(text, scale, 1, &baseline);
  cv::Mat patch(size.height + baseline + 4, size.width + 4, image.type(), cv::Scalar::all(255));
  cv::putText(patch, text, {2, size.height + 1}, kFont, scale, color, 1, cv::LINE_AA);
  cv::Mat rotated;
  cv::rotate(patch, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  const int x0 = std::clamp(x - rotated.cols / 2, 0, std::max(0, image.cols - rotated.cols));
  const int y0 = std::clamp(y - rotated.rows / 2, 0, std::max(0, image.rows - rotated.rows));
  const cv::Rect roi(x0, y0, std::min(rotated.cols, image.cols - x0),
                     std::min(rotated.rows, image.rows - y0));
  if (roi.width <= 0 || roi.height <= 0) return;
  // Copy only the ink so the patch's background does not cover grid lines.
  cv::Mat gray;
  cv::cvtColor(rotated(cv::Rect(0, 0, roi.width, roi.height)), gray, cv::COLOR_BGR2GRAY);
  cv::Mat ink = gray < 250;
  rotated(cv::Rect(0, 0, roi.width, roi.height)).copyTo(image(roi), ink);
}

void DrawLegend(cv::Mat& image, const std::vector<LegendItem>& items, cv::Point top_right,
                double scale) {
  if (items.empty()) return;
  const int sample = 22, pad = 6;
  int line_h = 0, text_w = 0;
  for (const auto& item : items) {
    int baseline = 0;
    const cv::Size s = TextSize(item.label, scale, 1, &baseline);
    line_h = std::max(line_h, s.height + baseline + 4);
    text_w = std::max(text_w, s.width);
  }
  const int w = pad * 3 + sample + text_w;
  const int h = pad * 2 + line_h * static_cast<int>(items.size());
  const cv::Rect box(std::max(0, top_right.x - w), std::max(0, top_right.y), w, h);
  const cv::Rect clipped = box & cv::Rect(0, 0, image.cols, image.rows);
  if (clipped.area() <= 0) return;
  cv::Mat roi = image(clipped);
  cv::addWeighted(roi, 0.15, cv::Mat(roi.size(), roi.type(), cv::Scalar::all(255)), 0.85, 0, roi);
  cv::rectangle(image, clipped, cv::Scalar(120, 120, 120), 1);
  for (std::size_t i = 0; i < items.size(); ++i) {
    const int cy = box.y + pad + line_h * static_cast<int>(i) + line_h / 2;
    const int x0 = box.x + pad;
    if (items[i].line) {
      cv::line(image, {x0, cy}, {x0 + sample, cy}, items[i].color, 2, cv::LINE_AA);
    } else {
      cv::circle(image, {x0 + sample / 2, cy}, 4, items[i].color, cv::FILLED, cv::LINE_AA);
    }
    int baseline = 0;
    const cv::Size s = TextSize(items[i].label, scale, 1, &baseline);
    DrawText(image, items[i].label, {x0 + sample + pad, cy + s.height / 2}, scale,
             cv::Scalar(30, 30, 30));
  }
}

void DrawDashedLine(cv::Mat& image, cv::Point2d a, cv::Point2d b, const cv::Scalar& color,
                    int thickness, double dash, double gap) {
  const cv::Point2d d = b - a;
  const double length = std::hypot(d.x, d.y);
  if (length < 1e-9) return;
  const cv::Point2d u = d / length;
  for (double s = 0; s < length; s += dash + gap) {
    const double e = std::min(length, s + dash);
    const cv::Point2d p = a + u * s, q = a + u * e;
    cv::line(image, Fixed(p.x, p.y), Fixed(q.x, q.y), color, thickness, cv::LINE_AA, kShift);
  }
}

}  // namespace fvg::figures_detail
