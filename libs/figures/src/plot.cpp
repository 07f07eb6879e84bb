#include "fvg/figures/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "canvas.h"
#include "draw_util.h"
#include "fvg/core/error.h"
#include "fvg/figures/scene_figure.h"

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
  // Integer multiples of the step, so values are round (no accumulated 0.30000000000000004).
  const long first = static_cast<long>(std::ceil(lo / step - 1e-9));
  for (long k = first;; ++k) {
    const double t = k * step;
    if (t > hi + 1e-9 * step || ticks.size() > 100) break;
    ticks.push_back(k == 0 ? 0.0 : t);
  }
  return ticks;
}

std::vector<double> LogTicks(double lo, double hi) {
  std::vector<double> ticks;
  if (!(lo > 0) || !(hi > lo) || !std::isfinite(hi)) return ticks;
  const int e0 = static_cast<int>(std::floor(std::log10(lo) + 1e-9));
  const int e1 = static_cast<int>(std::ceil(std::log10(hi) - 1e-9));
  const bool fine = std::log10(hi / lo) < 2.0;
  for (int e = e0; e <= e1; ++e) {
    for (const double m : {1.0, 2.0, 5.0}) {
      if (m != 1.0 && !fine) continue;
      const double t = m * std::pow(10.0, e);
      if (t >= lo * (1 - 1e-9) && t <= hi * (1 + 1e-9)) ticks.push_back(t);
    }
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

std::vector<double> UniformBinEdges(double lo, double hi, int bins) {
  Require(bins >= 1 && std::isfinite(lo) && std::isfinite(hi) && hi > lo,
          "UniformBinEdges: need hi > lo and at least one bin");
  std::vector<double> edges(bins + 1);
  for (int i = 0; i <= bins; ++i) edges[i] = lo + (hi - lo) * i / bins;
  return edges;
}

// Named, not anonymous: Plot::Layout (external linkage) holds an Axes.
namespace plot_detail {
struct Axes {
  cv::Rect area;  // plot area in pixels
  double x0, x1, y0, y1;  // x in log10 units on a log axis
  bool x_log = false;
  double X(double x) const {
    const double u = x_log ? std::log10(x) : x;
    return area.x + (u - x0) / (x1 - x0) * area.width;
  }
  double Y(double y) const { return area.y + area.height - (y - y0) / (y1 - y0) * area.height; }
};
}  // namespace plot_detail

namespace {

using plot_detail::Axes;
constexpr double kTickScale = 0.42;
const cv::Scalar kGridColor(228, 228, 228), kFrameColor(60, 60, 60), kTextColor(30, 30, 30);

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

cv::Scalar SeriesColor(const cv::Scalar& requested, std::size_t index) {
  return requested[0] < 0 ? colors::Palette(index) : requested;
}

bool Usable(double v, bool log) { return std::isfinite(v) && (!log || v > 0); }

// Pixel positions where the data has ink (markers, line samples every ~3 px), so the legend and
// labels can be placed where they cover none.
void AppendSegmentSamples(cv::Point2d a, cv::Point2d b, std::vector<cv::Point2d>* out) {
  const double length = std::hypot(b.x - a.x, b.y - a.y);
  const int steps = std::max(1, static_cast<int>(length / 3.0));
  for (int k = 0; k <= steps; ++k) out->push_back(a + (b - a) * (static_cast<double>(k) / steps));
}

int CountInside(const std::vector<cv::Point2d>& points, const cv::Rect2d& box) {
  int n = 0;
  for (const auto& p : points) n += box.contains(p);
  return n;
}

double Overlap(const cv::Rect2d& a, const cv::Rect2d& b) { return (a & b).area(); }

// Draws the ticks, grid, frame, title and axis labels.
void DrawFrame(fd::Canvas& canvas, const PlotOptions& o, const Axes& axes, const std::vector<double>& yticks,
               const std::vector<double>& xticks, bool numeric_x) {
  const cv::Rect& a = axes.area;
  const double ystep = yticks.size() > 1 ? yticks[1] - yticks[0] : (axes.y1 - axes.y0);
  for (const double t : yticks) {
    const double y = axes.Y(t);
    if (o.grid) canvas.Line({double(a.x), y}, {double(a.br().x), y}, kGridColor, 1);
    canvas.Line({a.x - 5.0, y}, {double(a.x), y}, kFrameColor, 1);
    const std::string label = FormatTick(t, ystep);
    const cv::Size s = fd::TextSize(label, kTickScale, 1);
    canvas.Text(label, {a.x - 8.0, y + s.height / 2.0}, kTickScale, kTextColor, fd::Anchor::kEnd);
  }
  if (numeric_x) {
    const double xstep = xticks.size() > 1 ? xticks[1] - xticks[0] : 1.0;
    for (const double t : xticks) {
      const double x = axes.X(t);
      if (o.grid) canvas.Line({x, double(a.y)}, {x, double(a.br().y)}, kGridColor, 1);
      canvas.Line({x, double(a.br().y)}, {x, a.br().y + 5.0}, kFrameColor, 1);
      // On a log axis each tick is formatted for its own decade.
      const std::string label = axes.x_log ? FormatTick(t, t) : FormatTick(t, xstep);
      canvas.Text(label, {x, a.br().y + 20.0}, kTickScale, kTextColor, fd::Anchor::kMiddle);
    }
  }
  canvas.StrokeRect(cv::Rect2d(a.x, a.y, a.width, a.height), kFrameColor, 1);
  const cv::Size size = canvas.size();
  if (!o.title.empty()) canvas.Text(o.title, {size.width / 2.0, 27.0}, 0.6, cv::Scalar(0, 0, 0), fd::Anchor::kMiddle);
  if (!o.x_label.empty())
    canvas.Text(o.x_label, {a.x + a.width / 2.0, size.height - 10.0}, 0.5, kTextColor, fd::Anchor::kMiddle);
  if (!o.y_label.empty()) canvas.Text(o.y_label, {14.0, a.y + a.height / 2.0}, 0.5, kTextColor, fd::Anchor::kMiddle, false, true);
}

int LeftMargin(const PlotOptions& o, const std::vector<double>& yticks) {
  const double ystep = yticks.size() > 1 ? yticks[1] - yticks[0] : 1.0;
  int widest = 0;
  for (const double t : yticks) widest = std::max(widest, fd::TextSize(FormatTick(t, ystep), kTickScale, 1).width);
  return widest + 14 + (o.y_label.empty() ? 4 : 24);
}

// The best place for a box of `size` inside `area` (candidates from the corners inward), the
// number of ink samples it covers there.
cv::Rect2d PlaceInside(const cv::Rect& area, cv::Size size, const std::vector<cv::Point2d>& ink, int* covered) {
  const double m = 6;
  const double l = area.x + m, r = area.br().x - m - size.width;
  const double t = area.y + m, b = area.br().y - m - size.height;
  const double cx = area.x + (area.width - size.width) / 2.0, cy = area.y + (area.height - size.height) / 2.0;
  const cv::Point2d candidates[] = {{r, t}, {l, t}, {r, b}, {l, b}, {cx, t}, {cx, b}, {r, cy}, {l, cy}};
  cv::Rect2d best;
  int best_count = std::numeric_limits<int>::max();
  for (const auto& c : candidates) {
    if (c.x < area.x || c.y < area.y) continue;  // does not fit
    const cv::Rect2d box(c, cv::Size2d(size));
    const cv::Rect2d grown(box.x - 4, box.y - 4, box.width + 8, box.height + 8);
    const int n = CountInside(ink, grown);
    if (n < best_count) {
      best_count = n;
      best = box;
    }
  }
  *covered = best_count;
  return best;
}

}  // namespace

PlotSeries& Plot::AddLine(const std::string& name, const std::vector<double>& y, const std::vector<double>& x) {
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

PlotSeries& Plot::AddScatter(const std::string& name, const std::vector<double>& x, const std::vector<double>& y,
                             const std::vector<std::string>& labels) {
  Require(x.size() == y.size(), "Plot::AddScatter(" + name + "): x and y differ in size");
  Require(labels.empty() || labels.size() == x.size(), "Plot::AddScatter(" + name + "): one label per point");
  PlotSeries s;
  s.name = name;
  s.x = x;
  s.y = y;
  s.labels = labels;
  s.lines = false;
  s.markers = true;
  s.marker_radius = 5;
  series_.push_back(std::move(s));
  return series_.back();
}

PlotSeries& Plot::AddHistogram(const std::string& name, const std::vector<double>& values,
                               const std::vector<double>& edges, bool fraction) {
  Require(edges.size() >= 2, "Plot::AddHistogram(" + name + "): at least two bin edges");
  for (std::size_t i = 1; i < edges.size(); ++i)
    Require(edges[i] > edges[i - 1], "Plot::AddHistogram(" + name + "): bin edges must increase");
  std::vector<double> counts(edges.size() - 1, 0.0);
  std::size_t total = 0;
  for (const double v : values) {
    if (!std::isfinite(v)) continue;
    ++total;
    if (v < edges.front() || v > edges.back()) continue;
    std::size_t bin = std::upper_bound(edges.begin(), edges.end(), v) - edges.begin();
    bin = std::min(bin, edges.size() - 1);  // the last edge belongs to the last bin
    counts[bin - 1] += 1.0;
  }
  if (fraction && total > 0)
    for (double& c : counts) c /= static_cast<double>(total);
  PlotSeries s;
  s.name = name;
  s.x = edges;
  s.y = counts;
  s.steps = true;
  series_.push_back(std::move(s));
  return series_.back();
}

PlotSeries& Plot::AddCdf(const std::string& name, const std::vector<double>& values, std::size_t max_points) {
  std::vector<double> sorted;
  for (const double v : values)
    if (std::isfinite(v)) sorted.push_back(v);
  std::sort(sorted.begin(), sorted.end());
  PlotSeries s;
  s.name = name;
  const std::size_t n = sorted.size();
  max_points = std::max<std::size_t>(2, max_points);
  for (std::size_t k = 0; k < std::min(n, max_points); ++k) {
    // Evenly spaced ranks, the last one included: fraction of values <= x.
    const std::size_t i = n <= max_points ? k : (k * (n - 1)) / (max_points - 1);
    s.x.push_back(sorted[i]);
    s.y.push_back(static_cast<double>(i + 1) / n);
  }
  s.markers = false;
  series_.push_back(std::move(s));
  return series_.back();
}

void Plot::AddHorizontalLine(double y, const std::string& label, const cv::Scalar& color) {
  hlines_.push_back({y, label, color});
}

struct Plot::Layout {
  Axes axes;
  std::vector<double> xticks, yticks;
  std::vector<fd::LegendItem> legend;
  cv::Rect2d legend_box;  // empty: no legend
};

Plot::Layout Plot::ComputeLayout(cv::Size size) const {
  Require(size.width >= 160 && size.height >= 120, "Plot: image too small (at least 160 x 120)");
  const bool log = options_.x_log;
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& s : series_) {
    if (s.steps) {
      Require(s.x.size() == s.y.size() + 1, "Plot: histogram series '" + s.name + "' needs one more edge than values");
    } else {
      Require(s.x.size() == s.y.size(), "Plot: series '" + s.name + "': x and y differ in size");
    }
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!Usable(s.x[i], log)) continue;
      const double u = log ? std::log10(s.x[i]) : s.x[i];
      x0 = std::min(x0, u);
      x1 = std::max(x1, u);
    }
    for (std::size_t i = 0; i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i]) || (!s.steps && !Usable(s.x[i], log))) continue;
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
  auto to_axis = [log](double v) { return log ? std::log10(v) : v; };
  if (options_.x_min && Usable(*options_.x_min, log)) x0 = to_axis(*options_.x_min);
  if (options_.x_max && Usable(*options_.x_max, log)) x1 = to_axis(*options_.x_max);
  if (options_.y_min) y0 = *options_.y_min;
  if (options_.y_max) y1 = *options_.y_max;
  Require(x1 > x0 && y1 > y0, "Plot: empty axis range");

  Layout layout;
  const int top = options_.title.empty() ? 16 : 42, bottom = 56;
  const int area_h = std::max(20, size.height - top - bottom);
  layout.yticks = NiceTicks(y0, y1, std::max(3, area_h / 60));
  const int left = LeftMargin(options_, layout.yticks);
  for (std::size_t k = 0; k < series_.size(); ++k)
    if (!series_[k].name.empty())
      layout.legend.push_back({series_[k].name, SeriesColor(series_[k].color, k), series_[k].lines});
  const cv::Size legend_size = fd::LegendSize(layout.legend);

  auto make_axes = [&](int right) {
    Axes axes{cv::Rect(left, top, std::max(20, size.width - left - right), area_h), x0, x1, y0, y1, log};
    return axes;
  };
  auto x_ticks = [&](const Axes& axes) {
    return log ? LogTicks(std::pow(10.0, x0), std::pow(10.0, x1)) : NiceTicks(x0, x1, std::max(3, axes.area.width / 90));
  };
  layout.axes = make_axes(18);
  layout.xticks = x_ticks(layout.axes);
  if (!options_.legend || layout.legend.empty()) return layout;

  // Ink of the data in pixels.
  std::vector<cv::Point2d> ink;
  const Axes& axes = layout.axes;
  for (const auto& s : series_) {
    cv::Point2d previous;
    bool have_previous = false;
    for (std::size_t i = 0; i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i]) || !Usable(s.x[i], log) || (s.steps && !Usable(s.x[i + 1], log))) {
        have_previous = false;
        continue;
      }
      const cv::Point2d p(axes.X(s.x[i]), axes.Y(s.y[i]));
      if (s.steps) {
        const cv::Point2d q(axes.X(s.x[i + 1]), p.y);
        if (have_previous) AppendSegmentSamples(previous, p, &ink);
        AppendSegmentSamples(p, q, &ink);
        previous = q;
      } else {
        if (s.markers) ink.push_back(p);
        if (s.lines && have_previous) AppendSegmentSamples(previous, p, &ink);
        previous = p;
      }
      have_previous = true;
    }
  }
  for (const auto& h : hlines_)
    if (std::isfinite(h.y))
      AppendSegmentSamples({double(axes.area.x), axes.Y(h.y)}, {double(axes.area.br().x), axes.Y(h.y)}, &ink);
  int covered = 0;
  layout.legend_box = PlaceInside(axes.area, legend_size, ink, &covered);
  if (covered > 0 || layout.legend_box.area() <= 0) {
    // Every place inside covers data: beside the axes, on the right.
    layout.axes = make_axes(legend_size.width + 24);
    layout.xticks = x_ticks(layout.axes);
    layout.legend_box = cv::Rect2d(layout.axes.area.br().x + 10, layout.axes.area.y, legend_size.width, legend_size.height);
  }
  return layout;
}

void Plot::LayoutFor(cv::Size size, cv::Rect* plot_area, cv::Rect* legend) const {
  const Layout layout = ComputeLayout(size);
  if (plot_area) *plot_area = layout.axes.area;
  if (legend) {
    const cv::Rect2d& b = layout.legend_box;
    *legend = cv::Rect(static_cast<int>(std::lround(b.x)), static_cast<int>(std::lround(b.y)),
                       static_cast<int>(std::lround(b.width)), static_cast<int>(std::lround(b.height)));
  }
}

void Plot::Draw(fd::Canvas& canvas) const {
  const Layout layout = ComputeLayout(canvas.size());
  const Axes& axes = layout.axes;
  const bool log = options_.x_log;
  DrawFrame(canvas, options_, axes, layout.yticks, layout.xticks, true);

  // Data, clipped to the plot area (coordinates relative to it).
  const cv::Point2d origin(axes.area.x, axes.area.y);
  canvas.Push(origin, axes.area.size());
  for (const auto& h : hlines_) {
    if (!std::isfinite(h.y)) continue;
    const double y = axes.Y(h.y) - origin.y;
    canvas.Line({0, y}, {static_cast<double>(axes.area.width), y}, h.color, 1, true);
  }
  struct Marker {
    cv::Point2d at;  // absolute pixels
    int radius;
    const std::string* label;
    cv::Scalar color;
  };
  std::vector<Marker> markers;
  for (std::size_t k = 0; k < series_.size(); ++k) {
    const PlotSeries& s = series_[k];
    const cv::Scalar color = SeriesColor(s.color, k);
    std::vector<cv::Point2d> run;
    auto flush = [&] {
      if ((s.lines || s.steps) && run.size() > 1) canvas.Polyline(run, false, color, s.thickness);
      run.clear();
    };
    for (std::size_t i = 0; i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i]) || !Usable(s.x[i], log) || (s.steps && !Usable(s.x[i + 1], log))) {
        flush();
        continue;
      }
      const cv::Point2d p(axes.X(s.x[i]) - origin.x, axes.Y(s.y[i]) - origin.y);
      if (s.steps) {
        run.push_back(p);
        run.push_back({axes.X(s.x[i + 1]) - origin.x, p.y});
        continue;
      }
      run.push_back(p);
      if (s.markers) markers.push_back({p + origin, s.marker_radius, i < s.labels.size() ? &s.labels[i] : nullptr, color});
    }
    flush();
  }
  for (const Marker& m : markers) canvas.Disc(m.at - origin, m.radius, m.color);
  canvas.Pop();

  // Reference-line labels at the left end of their line, over the data.
  for (const auto& h : hlines_) {
    if (h.label.empty() || !std::isfinite(h.y)) continue;
    canvas.Text(h.label, {axes.area.x + 6.0, axes.Y(h.y) - 4}, 0.4, h.color, fd::Anchor::kStart, true);
  }
  // Point labels: the first place around each marker that covers no other label, the legend or
  // a marker; the least covering one when none is free.
  std::vector<cv::Rect2d> taken;
  if (layout.legend_box.area() > 0) taken.push_back(layout.legend_box);
  const cv::Rect2d bounds(0, 0, canvas.size().width, canvas.size().height);
  constexpr double kLabelScale = 0.4;
  for (const Marker& m : markers) {
    if (m.label == nullptr || m.label->empty()) continue;
    int baseline = 0;
    const cv::Size s = fd::TextSize(*m.label, kLabelScale, 1, &baseline);
    const double r = m.radius + 3;
    // Top-left corners of the label box.
    const cv::Point2d corners[] = {{m.at.x + r, m.at.y - r - s.height},      {m.at.x + r, m.at.y + r},
                                   {m.at.x - r - s.width, m.at.y - r - s.height}, {m.at.x - r - s.width, m.at.y + r},
                                   {m.at.x - s.width / 2.0, m.at.y - r - s.height - 2},
                                   {m.at.x - s.width / 2.0, m.at.y + r + 2}};
    double best_score = std::numeric_limits<double>::infinity();
    cv::Rect2d best;
    for (const auto& c : corners) {
      const cv::Rect2d box(c.x, c.y, s.width, s.height + baseline);
      double score = 0;
      if ((box & bounds).area() < box.area()) score += 1e6;
      for (const auto& t : taken) score += 100 * Overlap(box, t);
      for (const Marker& other : markers)
        if (&other != &m && box.contains(other.at)) score += 10;
      if (score < best_score) {
        best_score = score;
        best = box;
      }
      if (score == 0) break;
    }
    taken.push_back(best);
    canvas.Text(*m.label, {best.x, best.y + s.height}, kLabelScale, kTextColor, fd::Anchor::kStart, true);
  }
  if (layout.legend_box.area() > 0) fd::DrawLegend(canvas, layout.legend, layout.legend_box.tl());
}

std::string Plot::Csv() const {
  std::ostringstream csv;
  csv << "series,x,x_end,y,label\n";
  for (const auto& s : series_) {
    for (std::size_t i = 0; i < s.y.size(); ++i) {
      csv << CsvField(s.name) << "," << CsvNumber(s.x[i]) << "," << (s.steps ? CsvNumber(s.x[i + 1]) : "") << ","
          << CsvNumber(s.y[i]) << "," << (i < s.labels.size() ? CsvField(s.labels[i]) : "") << "\n";
    }
  }
  for (const auto& h : hlines_) csv << CsvField(h.label.empty() ? "reference" : h.label) << ",,," << CsvNumber(h.y) << ",\n";
  return csv.str();
}

// ---------------------------------------------------------------------------------------------

void BarPlot::AddSeries(const std::string& name, const std::vector<double>& values, const cv::Scalar& color) {
  series_.push_back({name, values, color});
}

void BarPlot::Draw(fd::Canvas& canvas) const {
  const cv::Size size = canvas.size();
  Require(size.width >= 160 && size.height >= 120, "BarPlot: image too small (at least 160 x 120)");
  Require(!categories_.empty(), "BarPlot: no categories");
  for (const auto& s : series_)
    Require(s.values.size() == categories_.size(), "BarPlot: series '" + s.name + "' needs one value per category");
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
  const int top = options_.title.empty() ? 16 : 42, bottom = 56;
  const int area_h = std::max(20, size.height - top - bottom);
  const std::vector<double> yticks = NiceTicks(y0, y1, std::max(3, area_h / 60));
  const int left = LeftMargin(options_, yticks);
  std::vector<fd::LegendItem> legend;
  for (std::size_t k = 0; k < series_.size(); ++k)
    if (!series_[k].name.empty()) legend.push_back({series_[k].name, SeriesColor(series_[k].color, k), false});
  const bool show_legend = options_.legend && series_.size() > 1 && !legend.empty();
  const cv::Size legend_size = show_legend ? fd::LegendSize(legend) : cv::Size();
  const double n = static_cast<double>(categories_.size());
  const std::size_t groups = std::max<std::size_t>(1, series_.size());
  auto make_axes = [&](int right) {
    return Axes{cv::Rect(left, top, std::max(20, size.width - left - right), area_h), 0, n, y0, y1, false};
  };
  // Each bar's rectangle (and the room for its value above it).
  auto bar_rect = [&](const Axes& axes, std::size_t c, std::size_t k, double v) {
    const double slot = axes.area.width / n, bar_w = 0.8 * slot / groups;
    const double cx = axes.area.x + (c + 0.5) * slot;
    const double bar_left = cx - 0.4 * slot + k * bar_w;
    const double bar_top = std::max<double>(axes.area.y, axes.Y(std::max(v, 0.0)));
    const double bar_bottom = std::min<double>(axes.area.br().y, axes.Y(std::min(v, 0.0)));
    return cv::Rect2d(bar_left + 1, bar_top, std::max(1.0, bar_w - 2), std::max(1.0, bar_bottom - bar_top));
  };
  Axes axes = make_axes(18);
  cv::Rect2d legend_box;
  if (show_legend) {
    std::vector<cv::Point2d> ink;
    for (std::size_t c = 0; c < categories_.size(); ++c)
      for (std::size_t k = 0; k < series_.size(); ++k) {
        const double v = series_[k].values[c];
        if (!std::isfinite(v)) continue;
        const cv::Rect2d r = bar_rect(axes, c, k, v);
        for (double y = r.y - 14; y <= r.br().y; y += 4)
          for (double x = r.x; x <= r.br().x; x += 4) ink.emplace_back(x, y);
      }
    int covered = 0;
    legend_box = PlaceInside(axes.area, legend_size, ink, &covered);
    if (covered > 0 || legend_box.area() <= 0) {
      // Every place inside covers bars: beside them, on the right.
      axes = make_axes(legend_size.width + 24);
      legend_box = cv::Rect2d(axes.area.br().x + 10, axes.area.y, legend_size.width, legend_size.height);
    }
  }
  DrawFrame(canvas, options_, axes, yticks, {}, false);
  const double slot = axes.area.width / n;
  // Category labels shrink to fit their slot.
  double label_scale = kTickScale;
  for (const auto& c : categories_)
    while (label_scale > 0.28 && fd::TextSize(c, label_scale, 1).width > slot - 4) label_scale -= 0.02;
  for (std::size_t c = 0; c < categories_.size(); ++c) {
    const double cx = axes.area.x + (c + 0.5) * slot;
    canvas.Text(categories_[c], {cx, axes.area.br().y + 20.0}, label_scale, kTextColor, fd::Anchor::kMiddle);
    for (std::size_t k = 0; k < series_.size(); ++k) {
      const double v = series_[k].values[c];
      if (!std::isfinite(v)) continue;
      const cv::Rect2d bar = bar_rect(axes, c, k, v);
      canvas.FillRect(bar, SeriesColor(series_[k].color, k));
      if (show_values_) {
        char text[32];
        std::snprintf(text, sizeof(text), "%.3g", v);
        canvas.Text(text, {bar.x + bar.width / 2.0, bar.y - 4}, 0.38, kTextColor, fd::Anchor::kMiddle);
      }
    }
  }
  if (show_legend) fd::DrawLegend(canvas, legend, legend_box.tl());
}

std::string BarPlot::Csv() const {
  std::ostringstream csv;
  csv << "category";
  for (std::size_t k = 0; k < series_.size(); ++k)
    csv << "," << CsvField(series_[k].name.empty() ? "series " + std::to_string(k) : series_[k].name);
  csv << "\n";
  for (std::size_t c = 0; c < categories_.size(); ++c) {
    csv << CsvField(categories_[c]);
    for (const auto& s : series_) csv << "," << (c < s.values.size() ? CsvNumber(s.values[c]) : "");
    csv << "\n";
  }
  return csv.str();
}

}  // namespace fvg
