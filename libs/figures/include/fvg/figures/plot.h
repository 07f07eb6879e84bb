#pragma once
// 2D plots drawn with OpenCV: line plots (e.g. CEI / EEGI / prism area against the iteration),
// scatter plots and bar charts, with axes, "nice" ticks, axis labels, a title and a legend.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace fvg {

struct PlotSeries {
  std::string name;
  std::vector<double> x, y;   // same size; non-finite y values break the line
  cv::Scalar color{-1, -1, -1, -1};  // negative: taken from the palette
  int thickness = 2;
  bool lines = true;
  bool markers = false;
  int marker_radius = 3;
};

struct PlotOptions {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::optional<double> x_min, x_max, y_min, y_max;  // fixed ranges; unset: from the data
  bool legend = true;
  bool grid = true;
};

// Line and scatter plots share the same axes code; a scatter is a series with lines = false.
class Plot {
 public:
  Plot() = default;
  explicit Plot(PlotOptions options) : options_(std::move(options)) {}
  Plot(std::string title, std::string x_label, std::string y_label) {
    options_.title = std::move(title);
    options_.x_label = std::move(x_label);
    options_.y_label = std::move(y_label);
  }

  PlotOptions& options() { return options_; }

  // Adds a line series; `x` empty means 0, 1, 2, ... Returns the series for styling.
  PlotSeries& AddLine(const std::string& name, const std::vector<double>& y,
                      const std::vector<double>& x = {});
  PlotSeries& AddScatter(const std::string& name, const std::vector<double>& x,
                         const std::vector<double>& y);
  // A horizontal reference line across the plot (e.g. a threshold Φ), dashed, labelled.
  void AddHorizontalLine(double y, const std::string& label, const cv::Scalar& color);

  std::size_t series_count() const { return series_.size(); }

  // Draws into a white BGR image of the given size (at least 160 x 120).
  cv::Mat Render(int width, int height) const;
  // Render() written as PNG atomically.
  void Save(const std::filesystem::path& path, int width = 720, int height = 440) const;

 private:
  struct HLine {
    double y;
    std::string label;
    cv::Scalar color;
  };
  PlotOptions options_;
  std::vector<PlotSeries> series_;
  std::vector<HLine> hlines_;
};

// Bar chart: one bar per category, or groups of bars (one per series) per category.
class BarPlot {
 public:
  BarPlot() = default;
  explicit BarPlot(PlotOptions options) : options_(std::move(options)) {}
  BarPlot(std::string title, std::string x_label, std::string y_label) {
    options_.title = std::move(title);
    options_.x_label = std::move(x_label);
    options_.y_label = std::move(y_label);
  }
  PlotOptions& options() { return options_; }

  void SetCategories(const std::vector<std::string>& categories) { categories_ = categories; }
  // One value per category.
  void AddSeries(const std::string& name, const std::vector<double>& values,
                 const cv::Scalar& color = cv::Scalar(-1, -1, -1, -1));
  // Write each bar's value above it.
  void SetShowValues(bool show) { show_values_ = show; }

  cv::Mat Render(int width, int height) const;
  void Save(const std::filesystem::path& path, int width = 720, int height = 440) const;

 private:
  struct Series {
    std::string name;
    std::vector<double> values;
    cv::Scalar color;
  };
  PlotOptions options_;
  std::vector<std::string> categories_;
  std::vector<Series> series_;
  bool show_values_ = true;
};

// Tick positions covering [lo, hi] with a 1/2/5 x 10^k step, about `target_count` of them.
std::vector<double> NiceTicks(double lo, double hi, int target_count = 6);
// Short label for a tick value given the step (no trailing zeros, scientific when tiny/huge).
std::string FormatTick(double value, double step);

}  // namespace fvg
