#include "fvg/figures/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "draw_util.h"
#include "fvg/core/error.h"
#include "fvg/figures/scene_figure.h"
#include "fvg/io/image_io.h"

namespace fvg {

namespace fd = figures_detail;

std::vector<double> NiceTicks(double lo, double hi, int target_count) {
  std::vector<double> ticks;
  if (!std::isfinite(lo) || !std::isfinite(hi) || hi <= lo) return ticks;
  target_count = std::max(2, target_count);
  // Among 1/2/5 x 10^k steps, the one giving the tick count closest to the target.
  const double raw = (hi - lo) / target_count;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  double best = std::numeric_limits<double>::infinity();
  for (const double m : {0.5, 1.0, 2.0, 5.0, 10.0}) {
    const double candidate = m * mag;
    const double count = std::floor(hi / candidate + 1e-9) - std::ceil(lo / candidate - 1e-9) + 1;
    const double miss = std::abs(count - target_count);
    if (miss < best - 1e-9) {
      best = miss;
      step = candidate;
    }
  }
  const double first = std::ceil(lo / step - 1e-9) * step;
  for (double t = first; t <= hi + 1e-9 * step; t += step) {
    ticks.push_back(std::abs(t) < 1e-12 * step ? 0.0 : t);
    if (ticks.size() > 100) break;
  }
  return ticks;
}

std::string FormatTick(double value, double step) {
  char buffer[64];
  const double a = std::abs(value);
  if (a != 0 && (a >= 1e6 || a < 1e-3)) {
    std::snprintf(buffer, sizeof(buffer), "%.2g", value);
  } else {
    const int decimals = step > 0 ? std::clamp(static_cast<int>(std::ceil(-std::log10(step) - 1e-9)), 0, 6) : 2;
    std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  }
  return buffer;
}

namespace {

struct Axes {
  cv::Rect area;  // plot area in pixels
  double x0, x1, y0, y1;
  double X(double x) const { return area.x + (x - x0) / (x1 - x0) * area.width; }
  double Y(double y) const { return area.y + area.height - (y - y0) / (y1 - y0) * area.height; }
};

void ExpandRange(double* lo, double* hi) {
  if (!std::isfinite(*lo) || !std::isfinite(*hi)) {
    *lo = 0;
    *hi = 1;
    return;
  }
  if (*hi - *lo < 1e-12 * std::max(1.0, std::abs(*hi))) {
    const double d = std::max(1e-3, std::abs(*hi) * 0.1);
    *lo -= d;
    *hi += d;
    return;
  }
  const double pad = 0.05 * (*hi - *lo);
  *lo -= pad;
  *hi += pad;
}

// Draws frame, grid, ticks, labels and title; returns the axes mapping.
Axes DrawFrame(cv::Mat& image, const PlotOptions& o, double x0, double x1, double y0, double y1,
               bool numeric_x) {
  const int left = 78, right = 18, top = o.title.empty() ? 16 : 42, bottom = 56;
  Axes axes{cv::Rect(left, top, std::max(20, image.cols - left - right),
                     std::max(20, image.rows - top - bottom)),
            x0, x1, y0, y1};
  const cv::Scalar grid_color(228, 228, 228), frame_color(60, 60, 60), text_color(30, 30, 30);
  const auto yticks = NiceTicks(y0, y1, std::max(3, axes.area.height / 60));
  const double ystep = yticks.size() > 1 ? yticks[1] - yticks[0] : (y1 - y0);
  for (const double t : yticks) {
    const int y = static_cast<int>(std::lround(axes.Y(t)));
    if (o.grid) cv::line(image, {axes.area.x, y}, {axes.area.br().x, y}, grid_color, 1);
    cv::line(image, {axes.area.x - 5, y}, {axes.area.x, y}, frame_color, 1);
    const std::string label = FormatTick(t, ystep);
    const cv::Size s = fd::TextSize(label, 0.42, 1);
    fd::DrawText(image, label, {axes.area.x - 8 - s.width, y + s.height / 2}, 0.42, text_color);
  }
  if (numeric_x) {
    const auto xticks = NiceTicks(x0, x1, std::max(3, axes.area.width / 90));
    const double xstep = xticks.size() > 1 ? xticks[1] - xticks[0] : (x1 - x0);
    for (const double t : xticks) {
      const int x = static_cast<int>(std::lround(axes.X(t)));
      if (o.grid) cv::line(image, {x, axes.area.y}, {x, axes.area.br().y}, grid_color, 1);
      cv::line(image, {x, axes.area.br().y}, {x, axes.area.br().y + 5}, frame_color, 1);
      fd::DrawTextCentered(image, FormatTick(t, xstep), x, axes.area.br().y + 20, 0.42, text_color);
    }
  }
  cv::rectangle(image, axes.area, frame_color, 1);
  if (!o.title.empty()) fd::DrawTextCentered(image, o.title, image.cols / 2, 27, 0.6, cv::Scalar(0, 0, 0));
  if (!o.x_label.empty())
    fd::DrawTextCentered(image, o.x_label, axes.area.x + axes.area.width / 2, image.rows - 10, 0.5, text_color);
  if (!o.y_label.empty())
    fd::DrawTextVertical(image, o.y_label, 14, axes.area.y + axes.area.height / 2, 0.5, text_color);
  return axes;
}

cv::Scalar SeriesColor(const cv::Scalar& requested, std::size_t index) {
  return requested[0] < 0 ? colors::Palette(index) : requested;
}

}  // namespace

PlotSeries& Plot::AddLine(const std::string& name, const std::vector<double>& y,
                          const std::vector<double>& x) {
  PlotSeries s;
  s.name = name;
  s.y = y;
  if (x.empty()) {
    s.x.resize(y.size());
    for (std::size_t i = 0; i < y.size(); ++i) s.x[i] = static_cast<double>(i);
  } else {
    Require(x.size() == y.size(), "Plot::AddLine(" + name + "): x and y differ in size");
    s.x = x;
  }
  s.markers = y.size() <= 40;
  series_.push_back(std::move(s));
  return series_.back();
}

PlotSeries& Plot::AddScatter(const std::string& name, const std::vector<double>& x,
                             const std::vector<double>& y) {
  Require(x.size() == y.size(), "Plot::AddScatter(" + name + "): x and y differ in size");
  PlotSeries s;
  s.name = name;
  s.x = x;
  s.y = y;
  s.lines = false;
  s.markers = true;
  series_.push_back(std::move(s));
  return series_.back();
}

void Plot::AddHorizontalLine(double y, const std::string& label, const cv::Scalar& color) {
  hlines_.push_back({y, label, color});
}

cv::Mat Plot::Render(int width, int height) const {
  Require(width >= 160 && height >= 120, "Plot::Render: image too small (at least 160 x 120)");
  cv::Mat image(height, width, CV_8UC3, cv::Scalar::all(255));
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& s : series_) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]);
      y1 = std::max(y1, s.y[i]);
    }
  }
  for (const auto& h : hlines_) {
    if (!std::isfinite(h.y)) continue;
    y0 = std::min(y0, h.y);
    y1 = std::max(y1, h.y);
  }
  ExpandRange(&x0, &x1);
  ExpandRange(&y0, &y1);
  if (options_.x_min) x0 = *options_.x_min;
  if (options_.x_max) x1 = *options_.x_max;
  if (options_.y_min) y0 = *options_.y_min;
  if (options_.y_max) y1 = *options_.y_max;
  Require(x1 > x0 && y1 > y0, "Plot::Render: empty axis range");
  const Axes axes = DrawFrame(image, options_, x0, x1, y0, y1, true);

  cv::Mat plot_area = image(axes.area);
  std::vector<fd::LegendItem> legend;
  for (const auto& h : hlines_) {
    const double y = axes.Y(h.y) - axes.area.y;
    fd::DrawDashedLine(plot_area, {0, y}, {static_cast<double>(axes.area.width), y}, h.color, 1);
  }
  for (std::size_t k = 0; k < series_.size(); ++k) {
    const PlotSeries& s = series_[k];
    const cv::Scalar color = SeriesColor(s.color, k);
    std::vector<cv::Point> run;
    auto flush = [&] {
      if (s.lines && run.size() > 1)
        cv::polylines(plot_area, run, false, color, s.thickness, cv::LINE_AA, fd::kShift);
      run.clear();
    };
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
        flush();
        continue;
      }
      const double px = axes.X(s.x[i]) - axes.area.x, py = axes.Y(s.y[i]) - axes.area.y;
      run.push_back(fd::Fixed(px, py));
      if (s.markers)
        cv::circle(plot_area, fd::Fixed(px, py), s.marker_radius << fd::kShift, color, cv::FILLED,
                   cv::LINE_AA, fd::kShift);
    }
    flush();
    if (!s.name.empty()) legend.push_back({s.name, color, s.lines});
  }
  // Reference-line labels last, over the data, at the left end of their line.
  for (const auto& h : hlines_) {
    if (h.label.empty()) continue;
    const int y = static_cast<int>(std::lround(axes.Y(h.y) - axes.area.y));
    fd::DrawText(plot_area, h.label, {6, y - 4}, 0.4, h.color, 1, true);
  }
  if (options_.legend) fd::DrawLegend(image, legend, {axes.area.br().x - 6, axes.area.y + 6});
  return image;
}

void Plot::Save(const std::filesystem::path& path, int width, int height) const {
  WriteImageAtomic(path, Render(width, height));
}

void BarPlot::AddSeries(const std::string& name, const std::vector<double>& values,
                        const cv::Scalar& color) {
  series_.push_back({name, values, color});
}

cv::Mat BarPlot::Render(int width, int height) const {
  Require(width >= 160 && height >= 120, "BarPlot::Render: image too small (at least 160 x 120)");
  Require(!categories_.empty(), "BarPlot::Render: no categories");
  for (const auto& s : series_)
    Require(s.values.size() == categories_.size(),
            "BarPlot::Render: series '" + s.name + "' needs one value per category");
  cv::Mat image(height, width, CV_8UC3, cv::Scalar::all(255));
  double y0 = 0, y1 = 0;
  for (const auto& s : series_)
    for (const double v : s.values)
      if (std::isfinite(v)) {
        y0 = std::min(y0, v);
        y1 = std::max(y1, v);
      }
  if (y1 - y0 <= 0) y1 = y0 + 1;
  y1 += 0.12 * (y1 - y0);  // room for value labels
  if (y0 < 0) y0 -= 0.05 * (y1 - y0);
  if (options_.y_min) y0 = *options_.y_min;
  if (options_.y_max) y1 = *options_.y_max;
  const double n = static_cast<double>(categories_.size());
  const Axes axes = DrawFrame(image, options_, 0, n, y0, y1, false);
  const std::size_t groups = std::max<std::size_t>(1, series_.size());
  const double slot = axes.area.width / n;
  const double bar_w = 0.8 * slot / groups;
  std::vector<fd::LegendItem> legend;
  for (std::size_t c = 0; c < categories_.size(); ++c) {
    const double cx = axes.area.x + (c + 0.5) * slot;
    fd::DrawTextCentered(image, categories_[c], static_cast<int>(cx), axes.area.br().y + 20, 0.42,
                         cv::Scalar(30, 30, 30));
    for (std::size_t k = 0; k < series_.size(); ++k) {
      const double v = series_[k].values[c];
      if (!std::isfinite(v)) continue;
      const cv::Scalar color = SeriesColor(series_[k].color, k);
      const double left = cx - 0.4 * slot + k * bar_w;
      const double top = axes.Y(std::max(v, 0.0)), bottom = axes.Y(std::min(v, 0.0));
      const cv::Rect bar(static_cast<int>(std::lround(left + 1)), static_cast<int>(std::lround(top)),
                         std::max(1, static_cast<int>(std::lround(bar_w - 2))),
                         std::max(1, static_cast<int>(std::lround(bottom - top))));
      cv::rectangle(image, bar & axes.area, color, cv::FILLED);
      if (show_values_) {
        char text[32];
        std::snprintf(text, sizeof(text), "%.3g", v);
        fd::DrawTextCentered(image, text, bar.x + bar.width / 2, bar.y - 4, 0.38, cv::Scalar(30, 30, 30));
      }
    }
  }
  for (std::size_t k = 0; k < series_.size(); ++k)
    if (!series_[k].name.empty()) legend.push_back({series_[k].name, SeriesColor(series_[k].color, k), false});
  if (options_.legend && series_.size() > 1)
    fd::DrawLegend(image, legend, {axes.area.br().x - 6, axes.area.y + 6});
  return image;
}

void BarPlot::Save(const std::filesystem::path& path, int width, int height) const {
  WriteImageAtomic(path, Render(width, height));
}

}  // namespace fvg
