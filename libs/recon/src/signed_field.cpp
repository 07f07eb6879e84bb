#include "signed_field.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace fvg::recon_detail {

void SquaredDistanceTransform(const cv::Mat& feature, cv::Mat* out) {
  CV_Assert(feature.type() == CV_8UC1);
  const int w = feature.cols, h = feature.rows;
  const int none = w + h;  // larger than any distance inside the grid
  out->create(h, w, CV_32S);
  if (w == 0 || h == 0) return;
  // Phase 1: per column, the distance to the nearest feature pixel of that column (row by row,
  // so the loops run over contiguous memory).
  cv::Mat g(h, w, CV_32S);
  {
    const std::uint8_t* f = feature.ptr<std::uint8_t>(0);
    int* r = g.ptr<int>(0);
    for (int x = 0; x < w; ++x) r[x] = f[x] ? 0 : none;
  }
  for (int y = 1; y < h; ++y) {
    const std::uint8_t* f = feature.ptr<std::uint8_t>(y);
    const int* up = g.ptr<int>(y - 1);
    int* r = g.ptr<int>(y);
    for (int x = 0; x < w; ++x) r[x] = f[x] ? 0 : std::min(up[x] + 1, none);
  }
  for (int y = h - 2; y >= 0; --y) {
    const int* down = g.ptr<int>(y + 1);
    int* r = g.ptr<int>(y);
    for (int x = 0; x < w; ++x) r[x] = std::min(r[x], down[x] + 1);
  }
  // Phase 2: per row, the lower envelope of the parabolas (x - i)^2 + g(i)^2, in integers.
  std::vector<int> s(w), t(w), g2(w);
  for (int y = 0; y < h; ++y) {
    const int* gr = g.ptr<int>(y);
    for (int x = 0; x < w; ++x) g2[x] = gr[x] * gr[x];
    const int* gs = g2.data();
    int* d = out->ptr<int>(y);
    auto f = [gs](int x, int i) { return (x - i) * (x - i) + gs[i]; };
    int q = 0;
    s[0] = 0;
    t[0] = 0;
    for (int u = 1; u < w; ++u) {
      while (q >= 0 && f(t[q], s[q]) > f(t[q], u)) --q;
      if (q < 0) {
        q = 0;
        s[0] = u;
      } else {
        // First x where u is strictly better than s[q] (the numerator is >= 0 here).
        const int i = s[q];
        const int sep = (u * u - i * i + gs[u] - gs[i]) / (2 * (u - i));
        const int start = 1 + sep;
        if (start < w) {
          ++q;
          s[q] = u;
          t[q] = start;
        }
      }
    }
    for (int u = w - 1; u >= 0; --u) {
      d[u] = f(u, s[q]);
      if (u == t[q]) --q;
    }
  }
}

cv::Mat ExactSignedDistanceField(const cv::Mat& padded) {
  // distanceTransform: distance of every non-zero pixel to the nearest zero pixel (exact L2).
  const cv::Mat background = padded == 0;  // 255 on background
  cv::Mat dist_to_object, dist_to_background;
  cv::distanceTransform(background, dist_to_object, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  cv::distanceTransform(padded, dist_to_background, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  cv::Mat phi(padded.size(), CV_32F);
  for (int y = 0; y < padded.rows; ++y) {
    const std::uint8_t* p = padded.ptr<std::uint8_t>(y);
    const float* dobj = dist_to_object.ptr<float>(y);
    const float* dbg = dist_to_background.ptr<float>(y);
    float* out = phi.ptr<float>(y);
    for (int x = 0; x < padded.cols; ++x) out[x] = p[x] ? -(dbg[x] - 0.5f) : (dobj[x] - 0.5f);
  }
  return phi;
}

namespace {

std::int16_t Quantise(float phi) {
  return static_cast<std::int16_t>(std::clamp(std::round(phi * 16.0f), -32752.0f, 32752.0f));
}

// Quantise(sqrt(s2) - 0.5) for squared distances s2 (the outside value; the inside one is its
// negative): a table for the common range, the same float expression beyond it.
class DistanceQuantiser {
 public:
  DistanceQuantiser() : table_(kSize) {
    for (int s2 = 0; s2 < kSize; ++s2) table_[s2] = Quantise(std::sqrt(static_cast<float>(s2)) - 0.5f);
  }
  std::int16_t Outside(int s2) const {
    return s2 < kSize ? table_[s2] : Quantise(std::sqrt(static_cast<float>(s2)) - 0.5f);
  }
  std::int16_t Inside(int s2) const {
    return s2 < kSize ? static_cast<std::int16_t>(-table_[s2]) : Quantise(-(std::sqrt(static_cast<float>(s2)) - 0.5f));
  }

 private:
  static constexpr int kSize = 1 << 17;  // distances up to 362 px
  std::vector<std::int16_t> table_;
};

const DistanceQuantiser& Quantiser() {
  static const DistanceQuantiser q;
  return q;
}

constexpr std::int16_t kQuantisedMax = 32752;

// Tiles of the padded image near a change of the padded coverage: every pixel within
// kTile x dilate_tiles px of two differing neighbours lies in a band tile (the changed tiles,
// dilated). Beyond, the blurred mask is constant and phi is beyond the margins.
constexpr int kTile = 16;

struct Band {
  int tiles_x = 0, tiles_y = 0;
  std::vector<std::uint8_t> tile;  // 1: band
  // Per tile row, the runs [x0, x1) of band tiles, in padded pixels.
  std::vector<std::vector<std::pair<int, int>>> runs;
};

Band FindBand(const cv::Mat& padded_coverage, int dilate_tiles) {
  Band b;
  const int wp = padded_coverage.cols, hp = padded_coverage.rows;
  b.tiles_x = (wp + kTile - 1) / kTile;
  b.tiles_y = (hp + kTile - 1) / kTile;
  std::vector<std::uint8_t> changed(static_cast<std::size_t>(b.tiles_x) * b.tiles_y, 0);
  // Per row: which pixels differ from their right or lower neighbour (a loop the compiler
  // vectorises), then per tile whether any does (8 bytes at a time).
  std::vector<std::uint8_t> diff(static_cast<std::size_t>(b.tiles_x) * kTile, 0);
  for (int y = 0; y < hp; ++y) {
    const std::uint8_t* row = padded_coverage.ptr<std::uint8_t>(y);
    const std::uint8_t* next = y + 1 < hp ? padded_coverage.ptr<std::uint8_t>(y + 1) : row;
    std::uint8_t* d = diff.data();
    for (int x = 0; x + 1 < wp; ++x) d[x] = static_cast<std::uint8_t>((row[x] ^ row[x + 1]) | (row[x] ^ next[x]));
    d[wp - 1] = static_cast<std::uint8_t>(row[wp - 1] ^ next[wp - 1]);
    std::uint8_t* trow = changed.data() + static_cast<std::size_t>(y / kTile) * b.tiles_x;
    for (int tx = 0; tx < b.tiles_x; ++tx) {
      std::uint64_t any = 0;
      for (int k = 0; k < kTile; k += 8) {
        std::uint64_t word;
        std::memcpy(&word, d + tx * kTile + k, 8);
        any |= word;
      }
      if (any) trow[tx] = 1;
    }
  }
  b.tile.assign(changed.size(), 0);
  for (int ty = 0; ty < b.tiles_y; ++ty)
    for (int tx = 0; tx < b.tiles_x; ++tx) {
      if (!changed[static_cast<std::size_t>(ty) * b.tiles_x + tx]) continue;
      for (int dy = -dilate_tiles; dy <= dilate_tiles; ++dy)
        for (int dx = -dilate_tiles; dx <= dilate_tiles; ++dx) {
          const int x = tx + dx, y = ty + dy;
          if (x >= 0 && y >= 0 && x < b.tiles_x && y < b.tiles_y) b.tile[static_cast<std::size_t>(y) * b.tiles_x + x] = 1;
        }
    }
  b.runs.resize(b.tiles_y);
  for (int ty = 0; ty < b.tiles_y; ++ty) {
    const std::uint8_t* trow = b.tile.data() + static_cast<std::size_t>(ty) * b.tiles_x;
    for (int tx = 0; tx < b.tiles_x;) {
      if (!trow[tx]) {
        ++tx;
        continue;
      }
      int end = tx;
      while (end < b.tiles_x && trow[end]) ++end;
      b.runs[ty].emplace_back(tx * kTile, std::min(wp, end * kTile));
      tx = end;
    }
  }
  return b;
}

cv::Rect Clip(const cv::Rect& r, int w, int h) { return r & cv::Rect(0, 0, w, h); }

}  // namespace

void BuildFieldsBanded(HullView& v, const cv::Mat& coverage, const cv::Mat& binary, std::uint8_t frame_value,
                       bool subpixel, double sigma) {
  const int w = binary.cols, h = binary.rows;
  const int wp = w + 2, hp = h + 2;
  cv::Mat padded;
  cv::copyMakeBorder(binary, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(frame_value));
  const bool frame_is_object = frame_value != 0;

  // ---- phi (fixed point) ----
  v.phi_stride = wp;
  v.phi_q.assign(static_cast<std::size_t>(wp) * hp, 0);
  const cv::Rect image_box = cv::boundingRect(binary);
  const bool has_mask = image_box.area() > 0;
  const cv::Rect box(image_box.x + 1, image_box.y + 1, image_box.width, image_box.height);  // padded
  const int far = wp + hp;  // no object: larger than any distance
  // Chebyshev distance to the box (a lower bound of the distance to every mask pixel).
  auto box_distance = [&](int x, int y) {
    if (!has_mask) return far;
    const int dx = std::max({box.x - x, x - (box.x + box.width - 1), 0});
    const int dy = std::max({box.y - y, y - (box.y + box.height - 1), 0});
    return std::max(dx, dy);
  };
  auto frame_distance = [&](int x, int y) { return std::min(std::min(x, wp - 1 - x), std::min(y, hp - 1 - y)); };
  // Everywhere first the far formula: beyond the band box the distance to the mask exceeds
  // kFieldBandPx, and the Chebyshev distance to the box is the lower bound (integers:
  // (d - 0.5) * 16 = 16 d - 8). The boxes below overwrite what they cover.
  const int bx0 = has_mask ? box.x : 0, bx1 = has_mask ? box.x + box.width - 1 : 0;
  const int by0 = has_mask ? box.y : 0, by1 = has_mask ? box.y + box.height - 1 : 0;
  for (int y = 0; y < hp; ++y) {
    std::int16_t* out = v.phi_q.data() + static_cast<std::size_t>(y) * wp;
    const int dy = std::max(std::max(by0 - y, y - by1), 0);
    const int fy = std::min(y, hp - 1 - y);
    if (!has_mask) {
      for (int x = 0; x < wp; ++x) {
        const int d = frame_is_object ? std::min(fy, std::min(x, wp - 1 - x)) : far;
        out[x] = static_cast<std::int16_t>(std::min(16 * d - 8, static_cast<int>(kQuantisedMax)));
      }
    } else if (frame_is_object) {
      for (int x = 0; x < wp; ++x) {
        const int d = std::min(std::max(std::max(std::max(bx0 - x, x - bx1), 0), dy), std::min(fy, std::min(x, wp - 1 - x)));
        out[x] = static_cast<std::int16_t>(std::min(16 * d - 8, static_cast<int>(kQuantisedMax)));
      }
    } else {
      for (int x = 0; x < wp; ++x) {
        const int d = std::max(std::max(std::max(bx0 - x, x - bx1), 0), dy);
        out[x] = static_cast<std::int16_t>(std::min(16 * d - 8, static_cast<int>(kQuantisedMax)));
      }
    }
  }
  const bool any_background = cv::countNonZero(padded) < static_cast<int>(padded.total());
  cv::Mat inside_d2;
  const cv::Rect inside_box = Clip(cv::Rect(box.x - 1, box.y - 1, box.width + 2, box.height + 2), wp, hp);
  if (has_mask) {
    // Outside: exact squared distances to the mask pixels (the frame is added below) within the
    // band box; beyond kFieldBandPx the same lower bound as the far formula.
    const cv::Rect band_box = Clip(cv::Rect(box.x - kFieldBandPx, box.y - kFieldBandPx, box.width + 2 * kFieldBandPx,
                                            box.height + 2 * kFieldBandPx),
                                   wp, hp);
    cv::Mat feature(band_box.size(), CV_8UC1, cv::Scalar(0));
    const cv::Rect image_part = band_box & cv::Rect(1, 1, w, h);
    binary(image_part - cv::Point(1, 1)).copyTo(feature(image_part - band_box.tl()));
    cv::Mat outside_d2;
    SquaredDistanceTransform(feature, &outside_d2);
    const cv::Mat inside_feature = padded(inside_box) == 0;
    SquaredDistanceTransform(inside_feature, &inside_d2);
    const int cap2 = kFieldBandPx * kFieldBandPx;
    const DistanceQuantiser& quantiser = Quantiser();
    for (int y = band_box.y; y < band_box.y + band_box.height; ++y) {
      const std::uint8_t* p = padded.ptr<std::uint8_t>(y);
      const int* od = outside_d2.ptr<int>(y - band_box.y);
      std::int16_t* out = v.phi_q.data() + static_cast<std::size_t>(y) * wp;
      const bool frame_row = y == 0 || y == hp - 1;
      for (int x = band_box.x; x < band_box.x + band_box.width; ++x) {
        if (p[x] == 0) {
          const int lc = box_distance(x, y);
          int s2 = std::max(lc * lc, std::min(od[x - band_box.x], cap2));
          if (frame_is_object) {
            const int f = frame_distance(x, y);
            s2 = std::min(s2, f * f);
          }
          out[x] = quantiser.Outside(s2);
        } else if (!frame_row && x != 0 && x != wp - 1) {  // a mask pixel (inside_box holds them all)
          const int s2 = inside_d2.at<int>(y - inside_box.y, x - inside_box.x);
          out[x] = any_background ? quantiser.Inside(s2) : -kQuantisedMax;
        }
      }
    }
  }
  if (frame_is_object) {
    // Frame pixels: within the inside box from its transform; elsewhere the pixel next to them
    // inside the image is background (it is not a mask pixel), so the distance is 1 (sqrt 2 at
    // the corners, whose 4-neighbours are frame).
    auto frame_pixel = [&](int x, int y) {
      std::int16_t& out = v.phi_q[static_cast<std::size_t>(y) * wp + x];
      if (!any_background) {
        out = -kQuantisedMax;
        return;
      }
      float d;
      if (has_mask && inside_box.contains(cv::Point(x, y)))
        d = std::sqrt(static_cast<float>(inside_d2.at<int>(y - inside_box.y, x - inside_box.x)));
      else
        d = ((x == 0 || x == wp - 1) && (y == 0 || y == hp - 1)) ? std::sqrt(2.0f) : 1.0f;
      out = Quantise(-(d - 0.5f));
    };
    for (int x = 0; x < wp; ++x) {
      frame_pixel(x, 0);
      frame_pixel(x, hp - 1);
    }
    for (int y = 1; y + 1 < hp; ++y) {
      frame_pixel(0, y);
      frame_pixel(wp - 1, y);
    }
  }
  v.phi_data = v.phi_q.data();

  // ---- band tiles ----
  cv::Mat padded_coverage;
  cv::copyMakeBorder(coverage, padded_coverage, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(frame_value));
  // OpenCV's float Gaussian kernel: size round(8 sigma + 1) | 1. The band holds every pixel
  // within its radius + 3 px of a change (the margins reach at most about that far).
  const int kernel_radius = (static_cast<int>(std::lround(8.0 * sigma + 1.0)) | 1) / 2;
  const Band band = FindBand(padded_coverage, subpixel ? 1 + (kernel_radius + 3) / kTile : 1);
  // Calls f(y, x0, x1) for the band pixels of padded row y (x in [x0, x1)), row-major.
  auto for_band_rows = [&](int y_begin, int y_end, auto&& f) {
    for (int y = y_begin; y < y_end; ++y)
      for (const auto& [x0, x1] : band.runs[y / kTile]) f(y, x0, x1);
  };
  // The padded rectangles of the band runs.
  std::vector<cv::Rect> run_rects;
  for (int ty = 0; ty < band.tiles_y; ++ty)
    for (const auto& [x0, x1] : band.runs[ty])
      run_rects.push_back(Clip(cv::Rect(x0, ty * kTile, x1 - x0, kTile), wp, hp));

  if (subpixel) {
    // The blurred mask on the band only: elsewhere phi is beyond the margins (the mask is
    // constant within 16 px), so Classify, the margins and the sets below never read it there.
    // The unit mask is converted where the blur of the runs reads it (a kernel radius around).
    // Blurred on the runs grown by one pixel: the cells of band pixels read their right and
    // lower neighbours.
    std::vector<cv::Rect> blur_rects;
    for (const cv::Rect& r : run_rects) blur_rects.push_back(Clip(cv::Rect(r.x - 1, r.y - 1, r.width + 2, r.height + 2), wp, hp));
    // Each rectangle is blurred from a copy of it and the kernel's reach around it (clipped
    // where the image ends, which BORDER_REPLICATE then continues as the whole image's blur does).
    const int reach = kernel_radius + 1;
    v.blurred.create(hp, wp, CV_32F);
    cv::Mat unit, blurred_around;
    for (const cv::Rect& r : blur_rects) {
      const cv::Rect around = Clip(cv::Rect(r.x - reach, r.y - reach, r.width + 2 * reach, r.height + 2 * reach), wp, hp);
      padded_coverage(around).convertTo(unit, CV_32F, 1.0 / 255.0);
      cv::GaussianBlur(unit, blurred_around, cv::Size(0, 0), sigma, sigma, cv::BORDER_REPLICATE);
      blurred_around(r - around.tl()).copyTo(v.blurred(r));
    }
    v.blurred_data = v.blurred.ptr<float>(0);
    v.blurred_stride = static_cast<int>(v.blurred.step1());
    // Margins (see BuildFieldsDense): only band pixels can raise them above 0.
    double worst_out = 0.0, worst_in = 0.0;
    for_band_rows(0, hp, [&](int y, int x0, int x1) {
      const std::int16_t* ph = v.phi_q.data() + static_cast<std::size_t>(y) * v.phi_stride;
      const float* bl = v.blurred.ptr<float>(y);
      for (int x = x0; x < x1; ++x) {
        if (bl[x] >= 0.5f) worst_out = std::max(worst_out, ph[x] / 16.0);
        else worst_in = std::max(worst_in, -ph[x] / 16.0);
      }
    });
    v.margin_out = worst_out + 1.41421357 + 1.0 / 16.0 + 1e-6;
    v.margin_in = worst_in + 1.41421357 + 1.0 / 16.0 + 1e-6;
  }

  // ---- outline sets (image coordinates) ----
  cv::Mat in_set = binary.clone(), out_set;
  cv::bitwise_not(binary, out_set);
  for_band_rows(1, hp - 1, [&](int py, int x0, int x1) {
    const int y = py - 1;
    std::uint8_t* irow = in_set.ptr<std::uint8_t>(y);
    std::uint8_t* orow = out_set.ptr<std::uint8_t>(y);
    for (int px = std::max(x0, 1); px < std::min(x1, wp - 1); ++px) {
      const int x = px - 1;
      if (subpixel) {
        const double ph = v.phi_q[static_cast<std::size_t>(py) * v.phi_stride + px] / 16.0;
        const float bl = v.blurred.ptr<float>(py)[px];
        irow[x] = (bl >= 0.5f || ph < -v.margin_in) ? 255 : 0;
        orow[x] = (bl < 0.5f || ph > v.margin_out) ? 255 : 0;
      }
    }
  });
  std::vector<cv::Rect> image_rects;  // the band runs in image coordinates
  for (const cv::Rect& r : run_rects) {
    const cv::Rect ir = Clip(r - cv::Point(1, 1), w, h);
    if (ir.area() > 0) image_rects.push_back(ir);
  }
  if (subpixel) {
    const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3));
    cv::Mat in_dilated = in_set.clone(), out_dilated = out_set.clone();
    for (const cv::Rect& r : image_rects) {
      cv::dilate(in_set(r), in_dilated(r), kernel, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
      cv::dilate(out_set(r), out_dilated(r), kernel, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    }
    in_set = in_dilated;
    out_set = out_dilated;
  }
  // Outline pixels (see BuildFieldsDense), row-major: away from the band no pixel has a
  // 4-neighbour of the other class, so only the band and (with_edge) the image edge count.
  auto collect_outline = [&](const cv::Mat& set, bool with_edge, std::vector<float>* out) {
    auto test = [&](int x, int y) {
      const std::uint8_t* row = set.ptr<std::uint8_t>(y);
      if (!row[x]) return;
      const std::uint8_t* up = y > 0 ? set.ptr<std::uint8_t>(y - 1) : nullptr;
      const std::uint8_t* down = y + 1 < set.rows ? set.ptr<std::uint8_t>(y + 1) : nullptr;
      const bool edge = !up || !down || x == 0 || x + 1 == set.cols;
      if ((with_edge && edge) || (up && !up[x]) || (down && !down[x]) || (x > 0 && !row[x - 1]) ||
          (x + 1 < set.cols && !row[x + 1])) {
        out->push_back(static_cast<float>(x));
        out->push_back(static_cast<float>(y));
      }
    };
    std::vector<std::pair<int, int>> spans;
    for (int y = 0; y < h; ++y) {
      // The x ranges to test in this row: the band's runs, and the image edge with_edge.
      spans.clear();
      for (const auto& [px0, px1] : band.runs[(y + 1) / kTile]) {
        const int x0 = std::max(px0 - 1, 0), x1 = std::min(px1 - 1, w);
        if (x1 > x0) spans.emplace_back(x0, x1);
      }
      if (with_edge) {
        if (y == 0 || y + 1 == h) {
          spans.emplace_back(0, w);
        } else {
          spans.emplace_back(0, 1);
          spans.emplace_back(w - 1, w);
        }
      }
      std::sort(spans.begin(), spans.end());
      int next = 0;  // first x not yet tested
      for (const auto& [x0, x1] : spans) {
        for (int x = std::max(x0, next); x < x1; ++x) test(x, y);
        next = std::max(next, x1);
      }
    }
  };
  collect_outline(in_set, true, &v.boundary_px);
  collect_outline(out_set, false, &v.background_boundary_px);
  v.outside_set = out_set;
  if (!subpixel) return;
  for (int y = 0; y < in_set.rows; ++y) {
    const std::uint8_t* row = in_set.ptr<std::uint8_t>(y);
    if (y == 0 || y + 1 == in_set.rows) {
      for (int x = 0; x < in_set.cols; ++x)
        if (row[x]) {
          v.edge_px.push_back(static_cast<float>(x));
          v.edge_px.push_back(static_cast<float>(y));
        }
      continue;
    }
    for (int x = 0; x < in_set.cols; x += std::max(1, in_set.cols - 1))
      if (row[x]) {
        v.edge_px.push_back(static_cast<float>(x));
        v.edge_px.push_back(static_cast<float>(y));
      }
  }
  // Sub-cells the outline may cross: only cells with corners of both classes, all in the band.
  for_band_rows(1, v.blurred.rows - 2, [&](int y, int x0, int x1) {
    AppendContourCells(v.blurred, y, std::max(x0, 1), std::min(x1, v.blurred.cols - 2), &v.contour_x, &v.contour_y);
  });
}

void AppendContourCells(const cv::Mat& blurred, int y, int x_begin, int x_end, std::vector<float>* xs,
                        std::vector<float>* ys) {
  constexpr int kSub = HullView::kContourSubdivision;
  double grid[kSub + 1][kSub + 1];
  const float* r0 = blurred.ptr<float>(y);
  const float* r1 = blurred.ptr<float>(y + 1);
  for (int x = x_begin; x < x_end; ++x) {
    const double b00 = r0[x], b10 = r0[x + 1], b01 = r1[x], b11 = r1[x + 1];
    const double lo = std::min(std::min(b00, b10), std::min(b01, b11));
    const double hi = std::max(std::max(b00, b10), std::max(b01, b11));
    if (!(lo < 0.5 + 1e-9 && hi >= 0.5 - 1e-9)) continue;
    for (int sy = 0; sy <= kSub; ++sy)
      for (int sx = 0; sx <= kSub; ++sx) {
        const double fx = static_cast<double>(sx) / kSub, fy = static_cast<double>(sy) / kSub;
        const double a = b00 + fx * (b10 - b00);
        const double b = b01 + fx * (b11 - b01);
        grid[sy][sx] = a + fy * (b - a);
      }
    for (int sy = 0; sy < kSub; ++sy)
      for (int sx = 0; sx < kSub; ++sx) {
        const double c0 = grid[sy][sx], c1 = grid[sy][sx + 1], c2 = grid[sy + 1][sx], c3 = grid[sy + 1][sx + 1];
        const double slo = std::min(std::min(c0, c1), std::min(c2, c3));
        const double shi = std::max(std::max(c0, c1), std::max(c2, c3));
        if (!(slo < 0.5 + 1e-9 && shi >= 0.5 - 1e-9)) continue;
        // Padded cell (x, y) spans image coordinates [x - 1, x] x [y - 1, y].
        xs->push_back(static_cast<float>(x - 1 + (sx + 0.5) / kSub));
        ys->push_back(static_cast<float>(y - 1 + (sy + 0.5) / kSub));
      }
  }
}

}  // namespace fvg::recon_detail
