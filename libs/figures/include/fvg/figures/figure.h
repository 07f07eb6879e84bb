#pragma once
// What plots, scene figures and grids of them have in common: each is drawn once through an
// internal canvas into a PNG (OpenCV raster) and an SVG (vector) of the same layout, and gives
// the data it shows as CSV, so a figure in a paper can be restyled or re-plotted from its numbers.
//
//   figure.Save("figures/cdf.png", {720, 440});   // cdf.png, cdf.svg, and cdf.csv when it has data
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace fvg {

namespace figures_detail {
class Canvas;
}

// Relative or absolute paths of the files one figure was written to.
struct SavedFigure {
  std::filesystem::path png, svg, csv;  // csv empty when the figure has no data of its own
};

class Figure {
 public:
  virtual ~Figure() = default;

  // Draws into the canvas' current frame (its size is the figure's size).
  virtual void Draw(figures_detail::Canvas& canvas) const = 0;
  // Size used when none is given.
  virtual cv::Size DefaultSize() const = 0;
  // The data drawn, as CSV with a header line; empty when the figure has none of its own
  // (a scene figure's data are its PLY files).
  virtual std::string Csv() const { return {}; }

  // A white BGR image of `size` (DefaultSize() when empty) with the figure drawn in it.
  cv::Mat RenderImage(cv::Size size = {}) const;
  // The same figure as an SVG document.
  std::string RenderSvg(cv::Size size = {}) const;
  // Writes `png_path` and, beside it with the same stem, .svg and (when there is data) .csv,
  // each atomically. Returns the paths written.
  SavedFigure SaveAll(const std::filesystem::path& png_path, cv::Size size = {}) const;
};

// Figures side by side in a grid, each in a panel of its own size, with a caption under each and
// an optional title above. Its CSV holds every panel's rows with a leading `panel` column (the
// panel's caption, or its index) when the panels' CSV headers agree.
class FigureGrid : public Figure {
 public:
  explicit FigureGrid(int columns = 1, std::string title = "") : columns_(columns), title_(std::move(title)) {}
  void Add(std::shared_ptr<const Figure> figure, cv::Size size = {}, std::string caption = "");
  // A thin grey frame around every panel (tiles of pictures).
  void SetFramed(bool framed) { framed_ = framed; }
  std::size_t size() const { return panels_.size(); }

  void Draw(figures_detail::Canvas& canvas) const override;
  cv::Size DefaultSize() const override;
  std::string Csv() const override;

 private:
  struct Panel {
    std::shared_ptr<const Figure> figure;
    cv::Size size;
    std::string caption;
  };
  // Panel origins and the grid's size.
  cv::Size Layout(std::vector<cv::Point>* origins) const;
  int columns_;
  std::string title_;
  std::vector<Panel> panels_;
  bool framed_ = false;
};

// A raster image (e.g. a photo with drawn contours) as a figure: PNG and an SVG that embeds it.
class ImageFigure : public Figure {
 public:
  explicit ImageFigure(cv::Mat bgr) : image_(std::move(bgr)) {}
  void Draw(figures_detail::Canvas& canvas) const override;
  cv::Size DefaultSize() const override { return image_.size(); }

 private:
  cv::Mat image_;
};

// One CSV field: quoted (with doubled quotes) when it holds a comma, quote or line break.
std::string CsvField(const std::string& text);
// A number for CSV: up to 9 significant digits; empty for NaN and infinities.
std::string CsvNumber(double value);

}  // namespace fvg
