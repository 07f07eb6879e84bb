#include "fvg/figures/figure.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "canvas.h"
#include "draw_util.h"
#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/io/image_io.h"

namespace fvg {

namespace fd = figures_detail;

namespace {
cv::Size SizeOr(const Figure& figure, cv::Size size) {
  if (size.width <= 0 || size.height <= 0) size = figure.DefaultSize();
  Require(size.width > 0 && size.height > 0, "figure: the size must be positive");
  return size;
}
}  // namespace

cv::Mat Figure::RenderImage(cv::Size size) const {
  size = SizeOr(*this, size);
  cv::Mat image(size, CV_8UC3, cv::Scalar::all(255));
  auto canvas = fd::MakeRasterCanvas(&image);
  Draw(*canvas);
  return image;
}

std::string Figure::RenderSvg(cv::Size size) const {
  size = SizeOr(*this, size);
  fd::SvgCanvas canvas(size);
  canvas.Fill(cv::Scalar::all(255));
  Draw(canvas);
  return canvas.Finish();
}

SavedFigure Figure::SaveAll(const std::filesystem::path& png_path, cv::Size size) const {
  SavedFigure saved;
  saved.png = png_path;
  saved.svg = std::filesystem::path(png_path).replace_extension(".svg");
  WriteImageAtomic(saved.png, RenderImage(size));
  WriteFileAtomic(saved.svg, RenderSvg(size));
  const std::string csv = Csv();
  if (!csv.empty()) {
    saved.csv = std::filesystem::path(png_path).replace_extension(".csv");
    WriteFileAtomic(saved.csv, csv);
  }
  return saved;
}

// ---------------------------------------------------------------------------------------------

namespace {
constexpr int kPad = 6, kCaptionHeight = 26, kTitleHeight = 34;
}

void FigureGrid::Add(std::shared_ptr<const Figure> figure, cv::Size size, std::string caption) {
  Require(figure != nullptr, "FigureGrid::Add: no figure");
  if (size.width <= 0 || size.height <= 0) size = figure->DefaultSize();
  panels_.push_back({std::move(figure), size, std::move(caption)});
}

cv::Size FigureGrid::Layout(std::vector<cv::Point>* origins) const {
  const int n = static_cast<int>(panels_.size());
  const int cols = std::max(1, std::min(columns_, n));
  const int rows = (n + cols - 1) / cols;
  bool captions = false;
  for (const auto& p : panels_) captions |= !p.caption.empty();
  std::vector<int> widths(cols, 0), heights(rows, 0);
  for (int i = 0; i < n; ++i) {
    widths[i % cols] = std::max(widths[i % cols], panels_[i].size.width);
    heights[i / cols] = std::max(heights[i / cols], panels_[i].size.height);
  }
  const int caption_h = captions ? kCaptionHeight : 0;
  const int title_h = title_.empty() ? 0 : kTitleHeight;
  if (origins) origins->clear();
  int y = title_h + kPad;
  for (int r = 0; r < rows; ++r) {
    int x = kPad;
    for (int c = 0; c < cols && r * cols + c < n; ++c) {
      if (origins) origins->emplace_back(x, y);
      x += widths[c] + kPad;
    }
    y += heights[r] + caption_h + kPad;
  }
  int width = kPad;
  for (const int w : widths) width += w + kPad;
  return {std::max(width, 2 * kPad + 1), std::max(y, 2 * kPad + 1)};
}

cv::Size FigureGrid::DefaultSize() const { return Layout(nullptr); }

void FigureGrid::Draw(fd::Canvas& canvas) const {
  std::vector<cv::Point> origins;
  Layout(&origins);
  canvas.Fill(cv::Scalar::all(255));
  if (!title_.empty())
    canvas.Text(title_, {canvas.size().width / 2.0, 24.0}, 0.65, cv::Scalar(0, 0, 0), fd::Anchor::kMiddle);
  for (std::size_t i = 0; i < panels_.size(); ++i) {
    const Panel& p = panels_[i];
    canvas.Push(cv::Point2d(origins[i]), p.size);
    canvas.Fill(cv::Scalar::all(255));
    p.figure->Draw(canvas);
    canvas.Pop();
    if (framed_)
      canvas.StrokeRect(cv::Rect2d(origins[i].x - 1, origins[i].y - 1, p.size.width + 1, p.size.height + 1),
                        cv::Scalar(180, 180, 180), 1);
    if (!p.caption.empty())
      canvas.Text(p.caption, {origins[i].x + p.size.width / 2.0, origins[i].y + p.size.height + 18.0}, 0.5,
                  cv::Scalar(0, 0, 0), fd::Anchor::kMiddle);
  }
}

std::string FigureGrid::Csv() const {
  std::string header;
  std::ostringstream rows;
  bool any = false;
  for (std::size_t i = 0; i < panels_.size(); ++i) {
    const std::string csv = panels_[i].figure->Csv();
    if (csv.empty()) continue;
    std::istringstream lines(csv);
    std::string line;
    std::getline(lines, line);
    if (!any) {
      header = line;
      any = true;
    } else if (line != header) {
      return {};  // panels of different kinds: no common table
    }
    const std::string panel = CsvField(panels_[i].caption.empty() ? std::to_string(i) : panels_[i].caption);
    while (std::getline(lines, line))
      if (!line.empty()) rows << panel << "," << line << "\n";
  }
  if (!any) return {};
  return "panel," + header + "\n" + rows.str();
}

void ImageFigure::Draw(fd::Canvas& canvas) const {
  const cv::Size s = canvas.size();
  canvas.Image(image_, cv::Rect2d(0, 0, s.width, s.height));
}

std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"') quoted += "\"\"";
    else if (c == '\n' || c == '\r') quoted += ' ';
    else quoted += c;
  }
  return quoted + "\"";
}

std::string CsvNumber(double value) {
  if (!std::isfinite(value)) return {};
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.9g", value);
  return buffer;
}

}  // namespace fvg
