#include "canvas.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "draw_util.h"
#include "fvg/core/error.h"
#include "fvg/figures/html_report.h"

namespace fvg::figures_detail {
namespace {

// ---------------------------------------------------------------------------------------------
// OpenCV raster: anti-aliased drawing with 1/16 px sub-pixel positions; a frame is a view of the
// image (cv::Mat ROI), which clips everything drawn into it.
class RasterCanvas : public Canvas {
 public:
  explicit RasterCanvas(cv::Mat* image) : root_(image) {
    Require(image != nullptr && !image->empty() && image->type() == CV_8UC3,
            "raster canvas: a CV_8UC3 image is needed");
    frames_.push_back({cv::Point2d(0, 0), cv::Rect(0, 0, image->cols, image->rows), image->size()});
  }

  cv::Size size() const override { return frames_.back().size; }

  void Fill(const cv::Scalar& color) override { Target().setTo(color); }

  void Line(cv::Point2d a, cv::Point2d b, const cv::Scalar& color, double thickness, bool dashed) override {
    cv::Mat target = Target();
    const int t = Thickness(thickness);
    if (!dashed) {
      cv::line(target, P(a), P(b), color, t, cv::LINE_AA, kShift);
      return;
    }
    const cv::Point2d d = b - a;
    const double length = std::hypot(d.x, d.y);
    if (length < 1e-9) return;
    const cv::Point2d u = d / length;
    for (double s = 0; s < length; s += kDash + kGap) {
      const double e = std::min(length, s + kDash);
      cv::line(target, P(a + u * s), P(a + u * e), color, t, cv::LINE_AA, kShift);
    }
  }

  void Polyline(const std::vector<cv::Point2d>& points, bool closed, const cv::Scalar& color,
                double thickness) override {
    if (points.size() < 2) return;
    std::vector<cv::Point> fixed;
    fixed.reserve(points.size());
    for (const auto& p : points) fixed.push_back(P(p));
    cv::polylines(Target(), fixed, closed, color, Thickness(thickness), cv::LINE_AA, kShift);
  }

  void Disc(cv::Point2d center, double radius, const cv::Scalar& color) override {
    cv::circle(Target(), P(center), R(radius), color, cv::FILLED, cv::LINE_AA, kShift);
  }

  void Ring(cv::Point2d center, double radius, const cv::Scalar& color, double thickness) override {
    cv::circle(Target(), P(center), R(radius), color, Thickness(thickness), cv::LINE_AA, kShift);
  }

  void Dot(cv::Point2d at, const cv::Scalar& color) override {
    cv::Mat target = Target();
    const cv::Point2d p = at + Offset();
    const int x = static_cast<int>(std::lround(p.x)), y = static_cast<int>(std::lround(p.y));
    if (x >= 0 && y >= 0 && x < target.cols && y < target.rows)
      target.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uchar>(color[0]), cv::saturate_cast<uchar>(color[1]),
                                             cv::saturate_cast<uchar>(color[2]));
  }

  void FillRect(const cv::Rect2d& rect, const cv::Scalar& color, double opacity) override {
    cv::Mat target = Target();
    const cv::Point2d o = rect.tl() + Offset();
    // Pixel centres at integers: the rectangle [x, x + w) covers pixels round(x) .. round(x + w) - 1.
    const cv::Rect r(static_cast<int>(std::lround(o.x)), static_cast<int>(std::lround(o.y)),
                     static_cast<int>(std::lround(o.x + rect.width)) - static_cast<int>(std::lround(o.x)),
                     static_cast<int>(std::lround(o.y + rect.height)) - static_cast<int>(std::lround(o.y)));
    const cv::Rect clipped = r & cv::Rect(0, 0, target.cols, target.rows);
    if (clipped.area() <= 0) return;
    cv::Mat roi = target(clipped);
    if (opacity >= 1.0) {
      roi.setTo(color);
    } else {
      cv::addWeighted(roi, 1.0 - opacity, cv::Mat(roi.size(), roi.type(), color), opacity, 0, roi);
    }
  }

  void StrokeRect(const cv::Rect2d& rect, const cv::Scalar& color, double thickness) override {
    const cv::Point2d a = rect.tl(), b = rect.br();
    Polyline({a, {b.x, a.y}, b, {a.x, b.y}}, true, color, thickness);
  }

  void FillPolygon(const std::vector<cv::Point2d>& points, const cv::Scalar& color) override {
    if (points.size() < 3) return;
    std::vector<cv::Point> fixed;
    for (const auto& p : points) fixed.push_back(P(p));
    cv::fillConvexPoly(Target(), fixed, color, cv::LINE_AA, kShift);
  }

  void Text(const std::string& text, cv::Point2d origin, double scale, const cv::Scalar& color, Anchor anchor,
            bool halo, bool vertical) override {
    if (text.empty()) return;
    cv::Mat target = Target();
    int baseline = 0;
    const cv::Size s = TextSize(text, scale, 1, &baseline);
    const cv::Point2d o = origin + Offset();
    if (vertical) {
      cv::Mat patch(s.height + baseline + 4, s.width + 4, CV_8UC3, cv::Scalar::all(255));
      cv::putText(patch, text, {2, s.height + 1}, kFont, scale, color, 1, cv::LINE_AA);
      cv::Mat rotated;
      cv::rotate(patch, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
      const int x0 = static_cast<int>(std::lround(o.x)) - rotated.cols / 2;
      const int y0 = static_cast<int>(std::lround(o.y)) - rotated.rows / 2;
      const cv::Rect where = cv::Rect(x0, y0, rotated.cols, rotated.rows) & cv::Rect(0, 0, target.cols, target.rows);
      if (where.area() <= 0) return;
      const cv::Rect from(where.x - x0, where.y - y0, where.width, where.height);
      // Copy only the ink, so the patch's background does not cover grid lines.
      cv::Mat gray;
      cv::cvtColor(rotated(from), gray, cv::COLOR_BGR2GRAY);
      rotated(from).copyTo(target(where), gray < 250);
      return;
    }
    double x = o.x;
    if (anchor == Anchor::kMiddle) x -= s.width / 2.0;
    if (anchor == Anchor::kEnd) x -= s.width;
    const cv::Point at(static_cast<int>(std::lround(x)), static_cast<int>(std::lround(o.y)));
    if (halo) cv::putText(target, text, at, kFont, scale, cv::Scalar::all(255), 4, cv::LINE_AA);
    cv::putText(target, text, at, kFont, scale, color, 1, cv::LINE_AA);
  }

  void Image(const cv::Mat& bgr, const cv::Rect2d& where) override {
    cv::Mat target = Target();
    const cv::Point2d o = where.tl() + Offset();
    const cv::Rect r(static_cast<int>(std::lround(o.x)), static_cast<int>(std::lround(o.y)),
                     static_cast<int>(std::lround(where.width)), static_cast<int>(std::lround(where.height)));
    if (r.width <= 0 || r.height <= 0) return;
    cv::Mat scaled;
    cv::Mat source = bgr;
    if (source.channels() == 1) cv::cvtColor(source, source, cv::COLOR_GRAY2BGR);
    cv::resize(source, scaled, r.size(), 0, 0, cv::INTER_AREA);
    const cv::Rect clipped = r & cv::Rect(0, 0, target.cols, target.rows);
    if (clipped.area() <= 0) return;
    scaled(cv::Rect(clipped.x - r.x, clipped.y - r.y, clipped.width, clipped.height)).copyTo(target(clipped));
  }

  void Push(cv::Point2d origin, cv::Size size) override {
    const Frame& parent = frames_.back();
    const cv::Point2d absolute = parent.origin + origin;
    const cv::Rect wanted(static_cast<int>(std::lround(absolute.x)), static_cast<int>(std::lround(absolute.y)),
                          size.width, size.height);
    frames_.push_back({absolute, wanted & parent.clip, size});
  }

  void Pop() override {
    Require(frames_.size() > 1, "raster canvas: Pop() without Push()");
    frames_.pop_back();
  }

 private:
  static constexpr double kDash = 6.0, kGap = 4.0;
  struct Frame {
    cv::Point2d origin;  // of the frame, in image pixels
    cv::Rect clip;       // in image pixels
    cv::Size size;
  };
  cv::Mat Target() const {
    const cv::Rect& clip = frames_.back().clip;
    if (clip.area() <= 0) return cv::Mat(1, 1, CV_8UC3);  // fully clipped: draw nowhere
    return (*root_)(clip);
  }
  // From frame coordinates to the target view's.
  cv::Point2d Offset() const { return frames_.back().origin - cv::Point2d(frames_.back().clip.tl()); }
  cv::Point P(cv::Point2d p) const {
    p += Offset();
    return Fixed(p.x, p.y);
  }
  static int R(double radius) { return static_cast<int>(std::lround(std::max(0.0, radius) * (1 << kShift))); }
  static int Thickness(double t) { return std::max(1, static_cast<int>(std::lround(t))); }

  cv::Mat* root_;
  std::vector<Frame> frames_;
};

std::string Hex(const cv::Scalar& bgr) {
  char buffer[8];
  auto c = [](double v) { return static_cast<int>(std::clamp(std::lround(v), 0L, 255L)); };
  std::snprintf(buffer, sizeof(buffer), "#%02x%02x%02x", c(bgr[2]), c(bgr[1]), c(bgr[0]));
  return buffer;
}

// Coordinates with two decimals (1/100 px is far below what anyone sees) keep files small.
std::string N(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.2f", v);
  std::string s = buffer;
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  if (s == "-0") s = "0";
  return s;
}

}  // namespace

std::unique_ptr<Canvas> MakeRasterCanvas(cv::Mat* image) { return std::make_unique<RasterCanvas>(image); }

// ---------------------------------------------------------------------------------------------
// SVG: the pixel centre (x, y) is the SVG point (x + 0.5, y + 0.5); a frame is a translated
// group clipped to its rectangle.
struct SvgCanvas::Impl {
  cv::Size size;
  std::ostringstream body;
  std::vector<cv::Size> frames;
  int clip_ids = 0;
};

SvgCanvas::SvgCanvas(cv::Size size) : impl_(std::make_unique<Impl>()) {
  Require(size.width > 0 && size.height > 0, "SVG canvas: the size must be positive");
  impl_->size = size;
  impl_->frames.push_back(size);
}

SvgCanvas::~SvgCanvas() = default;

std::string SvgCanvas::Finish() {
  std::ostringstream svg;
  svg << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:xlink=\"http://www.w3.org/1999/xlink\" width=\""
      << impl_->size.width << "\" height=\"" << impl_->size.height << "\" viewBox=\"0 0 " << impl_->size.width << " "
      << impl_->size.height
      << "\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\" stroke-linecap=\"round\" "
         "stroke-linejoin=\"round\">\n"
      << impl_->body.str();
  for (std::size_t i = 1; i < impl_->frames.size(); ++i) svg << "</g></g>\n";
  svg << "</svg>\n";
  return svg.str();
}

cv::Size SvgCanvas::size() const { return impl_->frames.back(); }

void SvgCanvas::Fill(const cv::Scalar& color) {
  const cv::Size s = size();
  impl_->body << "<rect x=\"0\" y=\"0\" width=\"" << s.width << "\" height=\"" << s.height << "\" fill=\""
              << Hex(color) << "\"/>\n";
}

void SvgCanvas::Line(cv::Point2d a, cv::Point2d b, const cv::Scalar& color, double thickness, bool dashed) {
  impl_->body << "<line x1=\"" << N(a.x + 0.5) << "\" y1=\"" << N(a.y + 0.5) << "\" x2=\"" << N(b.x + 0.5)
              << "\" y2=\"" << N(b.y + 0.5) << "\" stroke=\"" << Hex(color) << "\" stroke-width=\""
              << N(std::max(1.0, thickness)) << "\"" << (dashed ? " stroke-dasharray=\"6 4\" stroke-linecap=\"butt\"" : "")
              << "/>\n";
}

void SvgCanvas::Polyline(const std::vector<cv::Point2d>& points, bool closed, const cv::Scalar& color,
                         double thickness) {
  if (points.size() < 2) return;
  impl_->body << "<" << (closed ? "polygon" : "polyline") << " fill=\"none\" stroke=\"" << Hex(color)
              << "\" stroke-width=\"" << N(std::max(1.0, thickness)) << "\" points=\"";
  for (std::size_t i = 0; i < points.size(); ++i)
    impl_->body << (i ? " " : "") << N(points[i].x + 0.5) << "," << N(points[i].y + 0.5);
  impl_->body << "\"/>\n";
}

void SvgCanvas::Disc(cv::Point2d center, double radius, const cv::Scalar& color) {
  impl_->body << "<circle cx=\"" << N(center.x + 0.5) << "\" cy=\"" << N(center.y + 0.5) << "\" r=\""
              << N(std::max(0.5, radius)) << "\" fill=\"" << Hex(color) << "\"/>\n";
}

void SvgCanvas::Ring(cv::Point2d center, double radius, const cv::Scalar& color, double thickness) {
  impl_->body << "<circle cx=\"" << N(center.x + 0.5) << "\" cy=\"" << N(center.y + 0.5) << "\" r=\""
              << N(std::max(0.5, radius)) << "\" fill=\"none\" stroke=\"" << Hex(color) << "\" stroke-width=\""
              << N(std::max(1.0, thickness)) << "\"/>\n";
}

void SvgCanvas::Dot(cv::Point2d at, const cv::Scalar& color) {
  impl_->body << "<rect x=\"" << N(at.x) << "\" y=\"" << N(at.y) << "\" width=\"1\" height=\"1\" fill=\""
              << Hex(color) << "\"/>\n";
}

void SvgCanvas::FillRect(const cv::Rect2d& rect, const cv::Scalar& color, double opacity) {
  impl_->body << "<rect x=\"" << N(rect.x) << "\" y=\"" << N(rect.y) << "\" width=\"" << N(rect.width)
              << "\" height=\"" << N(rect.height) << "\" fill=\"" << Hex(color) << "\"";
  if (opacity < 1.0) impl_->body << " fill-opacity=\"" << N(opacity) << "\"";
  impl_->body << "/>\n";
}

void SvgCanvas::StrokeRect(const cv::Rect2d& rect, const cv::Scalar& color, double thickness) {
  impl_->body << "<rect x=\"" << N(rect.x + 0.5) << "\" y=\"" << N(rect.y + 0.5) << "\" width=\""
              << N(rect.width) << "\" height=\"" << N(rect.height) << "\" fill=\"none\" stroke=\"" << Hex(color)
              << "\" stroke-width=\"" << N(std::max(1.0, thickness)) << "\"/>\n";
}

void SvgCanvas::FillPolygon(const std::vector<cv::Point2d>& points, const cv::Scalar& color) {
  if (points.size() < 3) return;
  impl_->body << "<polygon fill=\"" << Hex(color) << "\" stroke=\"" << Hex(color)
              << "\" stroke-width=\"0.5\" points=\"";
  for (std::size_t i = 0; i < points.size(); ++i)
    impl_->body << (i ? " " : "") << N(points[i].x + 0.5) << "," << N(points[i].y + 0.5);
  impl_->body << "\"/>\n";
}

void SvgCanvas::Text(const std::string& text, cv::Point2d origin, double scale, const cv::Scalar& color,
                     Anchor anchor, bool halo, bool vertical) {
  if (text.empty()) return;
  // Hershey simplex at scale 1 has a cap height of 22 px; DejaVu Sans' is 0.73 em.
  const double font_px = 30.0 * scale;
  impl_->body << "<text font-size=\"" << N(font_px) << "\" fill=\"" << Hex(color) << "\"";
  if (vertical) {
    int baseline = 0;
    const cv::Size s = TextSize(text, scale, 1, &baseline);
    impl_->body << " text-anchor=\"middle\" transform=\"translate(" << N(origin.x + 0.5 + s.height / 2.0) << ","
                << N(origin.y + 0.5) << ") rotate(-90)\" x=\"0\" y=\"0\"";
  } else {
    impl_->body << " x=\"" << N(origin.x + 0.5) << "\" y=\"" << N(origin.y + 0.5) << "\"";
    if (anchor == Anchor::kMiddle) impl_->body << " text-anchor=\"middle\"";
    if (anchor == Anchor::kEnd) impl_->body << " text-anchor=\"end\"";
  }
  if (halo) impl_->body << " stroke=\"#ffffff\" stroke-width=\"3\" paint-order=\"stroke\"";
  impl_->body << ">" << HtmlEscape(text) << "</text>\n";
}

void SvgCanvas::Image(const cv::Mat& bgr, const cv::Rect2d& where) {
  std::vector<uchar> png;
  cv::imencode(".png", bgr, png);
  impl_->body << "<image x=\"" << N(where.x) << "\" y=\"" << N(where.y) << "\" width=\"" << N(where.width)
              << "\" height=\"" << N(where.height) << "\" preserveAspectRatio=\"none\" xlink:href=\"data:image/png;base64,"
              << Base64(png.data(), png.size()) << "\"/>\n";
}

void SvgCanvas::Push(cv::Point2d origin, cv::Size size) {
  const int id = impl_->clip_ids++;
  impl_->body << "<clipPath id=\"f" << id << "\"><rect x=\"" << N(origin.x) << "\" y=\"" << N(origin.y)
              << "\" width=\"" << size.width << "\" height=\"" << size.height << "\"/></clipPath>\n"
              << "<g clip-path=\"url(#f" << id << ")\"><g transform=\"translate(" << N(origin.x) << ","
              << N(origin.y) << ")\">\n";
  impl_->frames.push_back(size);
}

void SvgCanvas::Pop() {
  Require(impl_->frames.size() > 1, "SVG canvas: Pop() without Push()");
  impl_->frames.pop_back();
  impl_->body << "</g></g>\n";
}

}  // namespace fvg::figures_detail
