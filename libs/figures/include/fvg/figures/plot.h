#pragma once
// 2D plots (PNG + SVG + CSV through fvg::Figure): line plots (e.g. CEI / EEGI / prism area
// against the iteration), scatter plots with labelled points, histograms, cumulative
// distributions and bar charts, with axes on round 1/2/5 ticks (or decades on a log axis), axis
// labels, a title and a legend placed where it covers no data (outside the axes when every
// place inside would).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "fvg/figures/figure.h"

namespace fvg {

struct PlotSeries {
  std::string name;
  // Same size; for `steps` x holds the bin edges (one more than y). Non-finite values break
  // the line.
  std::vector<double> x, y;
  std::vector<std::string> labels;  // empty or one per point: text beside its marker
  cv::Scalar color{-1, -1, -1, -1};  // negative: taken from the palette
  int thickness = 2;
  bool lines = true;
  bool markers = false;
  bool steps = false;  // histogram outline: y[i] over [x[i], x[i + 1])
  int marker_radius = 3;
};

struct PlotOptions {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::optional<double> x_min, x_max, y_min, y_max;  // fixed ranges; unset: from the data
  bool x_log = false;  // log10 x axis (non-positive x values are left out)
  bool legend = true;
  bool grid = true;
};

// Line and scatter plots share the same axes code; a scatter is a series with lines = false.
class Plot : public Figure {
 public:
  Plot() = default;
  explicit Plot(PlotOptions options) : options_(std::move(options)) {}
  Plot(std::string title, std::string x_label, std::string y_label) {
    options_.title = std::move(title);
    options_.x_label = std::move(x_label);
    options_.y_label = std::move(y_label);
  }

  PlotOptions& options() { return options_; }
  const PlotOptions& options() const { return options_; }

  // Adds a line series; `x` empty means 0, 1, 2, ... Returns the series for styling.
  PlotSeries& AddLine(const std::string& name, const std::vector<double>& y,
                      const std::vector<double>& x = {});
  // Markers only; `labels` (empty or one per point) are written beside the markers, placed so
  // that they do not cover each other, the legend or other markers where there is room.
  PlotSeries& AddScatter(const std::string& name, const std::vector<double>& x,
                         const std::vector<double>& y, const std::vector<std::string>& labels = {});
  // Histogram of `values` over the bins [edges[i], edges[i + 1]) (values outside are not
  // counted), drawn as a step outline so several overlay; as a fraction of all values when
  // `fraction`, else counts.
  PlotSeries& AddHistogram(const std::string& name, const std::vector<double>& values,
                           const std::vector<double>& edges, bool fraction = true);
  // Empirical cumulative distribution of `values` (fraction <= x), at most `max_points` points.
  PlotSeries& AddCdf(const std::string& name, const std::vector<double>& values, std::size_t max_points = 256);
  // A horizontal reference line across the plot (e.g. a threshold Φ), dashed, labelled.
  void AddHorizontalLine(double y, const std::string& label, const cv::Scalar& color);

  std::size_t series_count() const { return series_.size(); }
  const std::vector<PlotSeries>& series() const { return series_; }

  void Draw(figures_detail::Canvas& canvas) const override;
  cv::Size DefaultSize() const override { return {720, 440}; }
  // series,x,x_end,y,label (x_end: a histogram bin's upper edge).
  std::string Csv() const override;

  // Draws into a white BGR image of the given size (at least 160 x 120).
  cv::Mat Render(int width, int height) const { return RenderImage({width, height}); }
  // PNG at `path`, SVG and CSV beside it (SaveAll).
  void Save(const std::filesystem::path& path, int width = 720, int height = 440) const {
    SaveAll(path, {width, height});
  }

  // Where the plot area and the legend go for an image of `size` (the legend rectangle is empty
  // without named series).
  void LayoutFor(cv::Size size, cv::Rect* plot_area, cv::Rect* legend) const;

 private:
  struct HLine {
    double y;
    std::string label;
    cv::Scalar color;
  };
  struct Layout;
  Layout ComputeLayout(cv::Size size) const;
  PlotOptions options_;
  std::vector<PlotSeries> series_;
  std::vector<HLine> hlines_;
};

// Bar chart: one bar per category, or groups of bars (one per series) per category.
class BarPlot : public Figure {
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

  void Draw(figures_detail::Canvas& canvas) const override;
  cv::Size DefaultSize() const override { return {720, 440}; }
  // category,<one column per series>
  std::string Csv() const override;

  cv::Mat Render(int width, int height) const { return RenderImage({width, height}); }
  void Save(const std::filesystem::path& path, int width = 720, int height = 440) const {
    SaveAll(path, {width, height});
  }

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
// Ticks of a log axis over [lo, hi] (positive): the powers of ten, with 2 and 5 times them when
// the range spans less than two decades (more than two ticks always).
std::vector<double> LogTicks(double lo, double hi);
// Short label for a tick value given the step (no trailing zeros, scientific when tiny/huge).
std::string FormatTick(double value, double step);
// `bins` equal bins over [lo, hi] (bins + 1 edges).
std::vector<double> UniformBinEdges(double lo, double hi, int bins);

}  // namespace fvg
