#include "signed_field.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "fvg/core/error.h"

namespace fvg::recon_detail {

void SquaredDistanceTransform(const cv::Mat& feature, cv::Mat* out, int cap) {
  CV_Assert(feature.type() == CV_8UC1);
  const int w = feature.cols, h = feature.rows;
  // Column distances beyond `cap` are all `none`: their parabolas exceed cap^2 everywhere, so
  // they never give a distance the caller keeps and stay out of the envelope.
  const int none = cap >= 0 ? cap + 1 : w + h;  // w + h: larger than any distance inside the grid
  out->create(h, w, CV_32S);
  if (w == 0 || h == 0) return;
  // Phase 1: per column, the distance to the nearest feature pixel of that column (row by row,
  // so the loops run over contiguous memory; masks instead of selects, so that they vectorise).
  cv::Mat g(h, w, CV_32S);
  {
    const std::uint8_t* f = feature.ptr<std::uint8_t>(0);
    int* r = g.ptr<int>(0);
    for (int x = 0; x < w; ++x) r[x] = none & -static_cast<int>(f[x] == 0);
  }
  for (int y = 1; y < h; ++y) {
    const std::uint8_t* __restrict f = feature.ptr<std::uint8_t>(y);
    const int* __restrict up = g.ptr<int>(y - 1);
    int* __restrict r = g.ptr<int>(y);
    for (int x = 0; x < w; ++x) r[x] = std::min(up[x] + 1, none) & -static_cast<int>(f[x] == 0);
  }
  for (int y = h - 2; y >= 0; --y) {
    const int* __restrict down = g.ptr<int>(y + 1);
    int* __restrict r = g.ptr<int>(y);
    for (int x = 0; x < w; ++x) r[x] = std::min(r[x], down[x] + 1);
  }
  // Phase 2: per row, the lower envelope of the parabolas (x - i)^2 + g(i)^2, in integers.
  // Inside a run of feature pixels of the row (g = 0) the result is 0, and outside the run
  // the parabolas of its inner pixels lie above those of its two ends: only the ends enter
  // the envelope (a row through a silhouette is mostly such runs), the inner pixels get 0.
  // Columns with g = none enter it neither (see above); a row without any gets none^2.
  std::vector<int> s(w), t(w), g2(w);
  for (int y = 0; y < h; ++y) {
    const int* gr = g.ptr<int>(y);
    for (int x = 0; x < w; ++x) g2[x] = gr[x] * gr[x];
    const int* gs = g2.data();
    int* d = out->ptr<int>(y);
    auto f = [gs](int x, int i) { return (x - i) * (x - i) + gs[i]; };
    int q = -1;
    // Parabola u onto the envelope (columns in increasing order).
    auto insert = [&](int u) {
      while (q >= 0 && f(t[q], s[q]) > f(t[q], u)) --q;
      if (q < 0) {
        q = 0;
        s[0] = u;
        t[0] = 0;
        return;
      }
      // First x where u is strictly better than s[q] (the numerator is >= 0 here).
      const int i = s[q];
      const int sep = (u * u - i * i + gs[u] - gs[i]) / (2 * (u - i));
      const int start = 1 + sep;
      if (start < w) {
        ++q;
        s[q] = u;
        t[q] = start;
      }
    };
    for (int u = 0; u < w;) {
      if (gr[u] == 0) {  // a run of feature pixels [u, end): its two ends
        int end = u + 1;
        while (end < w && gr[end] == 0) ++end;
        insert(u);
        if (end - 1 > u) insert(end - 1);
        u = end;
        continue;
      }
      if (gr[u] != none) insert(u);
      ++u;
    }
    if (q < 0) {
      std::fill(d, d + w, none * none);
      continue;
    }
    // Envelope entry k holds the pixels [t[k], t[k + 1]) (t increases; the last one up to w).
    for (int k = 0; k <= q; ++k) {
      const int begin = t[k], end = k < q ? t[k + 1] : w;
      const int sk = s[k], gk = gs[sk];
      for (int u = begin; u < end; ++u) {
        const int dx = u - sk;
        d[u] = (dx * dx + gk) & -static_cast<int>(gr[u] != 0);
      }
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
  // Outside(s2) for s2 < 2^17 is Table()[s2].
  const std::int16_t* Table() const { return table_.data(); }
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

// Row y of the padded image (frame_value on its one-pixel frame, `image` inside) into `row`
// (wp elements), without materialising the padded image.
void PaddedRow(const cv::Mat& image, std::uint8_t frame_value, int y, std::uint8_t* row) {
  const int wp = image.cols + 2;
  if (y == 0 || y == image.rows + 1) {
    std::memset(row, frame_value, wp);
    return;
  }
  row[0] = row[wp - 1] = frame_value;
  std::memcpy(row + 1, image.ptr<std::uint8_t>(y - 1), image.cols);
}

// The padded rectangle `r` of the image padded by one pixel of frame_value (CV_8UC1).
cv::Mat PaddedPatch(const cv::Mat& image, std::uint8_t frame_value, const cv::Rect& r) {
  cv::Mat patch(r.size(), CV_8UC1, cv::Scalar(frame_value));
  const cv::Rect inner = r & cv::Rect(1, 1, image.cols, image.rows);
  if (inner.area() > 0) image(inner - cv::Point(1, 1)).copyTo(patch(inner - r.tl()));
  return patch;
}

// d[x] = whether padded pixel x of `row` differs from its right neighbour or from the pixel
// below it (`next`), for x in [0, n - 1); restrict-qualified so that the loop vectorises.
void RowChanges(const std::uint8_t* __restrict row, const std::uint8_t* __restrict next, std::uint8_t* __restrict d,
                int n) {
  for (int x = 0; x + 1 < n; ++x) d[x] = static_cast<std::uint8_t>((row[x] ^ row[x + 1]) | (row[x] ^ next[x]));
  d[n - 1] = static_cast<std::uint8_t>(row[n - 1] ^ next[n - 1]);
}

Band FindBand(const cv::Mat& coverage, std::uint8_t frame_value, int dilate_tiles) {
  Band b;
  const int wp = coverage.cols + 2, hp = coverage.rows + 2;
  b.tiles_x = (wp + kTile - 1) / kTile;
  b.tiles_y = (hp + kTile - 1) / kTile;
  std::vector<std::uint8_t> changed(static_cast<std::size_t>(b.tiles_x) * b.tiles_y, 0);
  // Per row: which pixels differ from their right or lower neighbour (a loop the compiler
  // vectorises), then per tile whether any does (8 bytes at a time).
  std::vector<std::uint8_t> diff(static_cast<std::size_t>(b.tiles_x) * kTile, 0);
  // Padded rows y and y + 1 in two buffers, taking turns.
  std::vector<std::uint8_t> rows(2 * static_cast<std::size_t>(wp));
  PaddedRow(coverage, frame_value, 0, rows.data());
  for (int y = 0; y < hp; ++y) {
    std::uint8_t* const row = rows.data() + (y & 1) * wp;
    std::uint8_t* const next = rows.data() + ((y + 1) & 1) * wp;
    if (y + 1 < hp) PaddedRow(coverage, frame_value, y + 1, next);
    else std::memcpy(next, row, wp);
    std::uint8_t* d = diff.data();
    RowChanges(row, next, d, wp);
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

// Calls keep(k) for the non-zero flags[k], k in [0, n), in order; flags holds n rounded up to
// 8 bytes, the bytes beyond n zero. Mostly zero: 8 at a time.
template <typename Keep>
void ForEachFlag(const std::uint8_t* flags, int n, Keep&& keep) {
  for (int k = 0; k < n; k += 8) {
    std::uint64_t word;
    std::memcpy(&word, flags + k, 8);
    if (!word) continue;
    for (int j = k; j < k + 8; ++j)
      if (flags[j]) keep(j);
  }
}

// The margins' maxima over n band pixels (phi_q, blurred): the largest phi_q of a pixel the
// blurred mask calls inside (out_q) and the largest -phi_q of one it calls outside (in_q), at
// least their values on entry. In 16 bits (|phi_q| <= kQuantisedMax) so that it vectorises.
void RunMargins(const std::int16_t* __restrict ph, const float* __restrict bl, int n, int* out_q, int* in_q) {
  std::int16_t out16 = 0, in16 = 0;
  for (int k = 0; k < n; ++k) {
    const std::int16_t inside = static_cast<std::int16_t>(-static_cast<std::int16_t>(bl[k] >= 0.5f));  // 0 or -1
    out16 = std::max(out16, static_cast<std::int16_t>(ph[k] & inside));
    in16 = std::max(in16, static_cast<std::int16_t>(static_cast<std::int16_t>(-ph[k]) & ~inside));
  }
  *out_q = std::max(*out_q, static_cast<int>(out16));
  *in_q = std::max(*in_q, static_cast<int>(in16));
}

// S' and T' before their dilation on n band pixels: in = blurred >= 0.5 or phi_q < in_below,
// out = blurred < 0.5 or phi_q > out_above (255 / 0).
void RunSets(const std::int16_t* __restrict ph, const float* __restrict bl, int n, std::int16_t in_below,
             std::int16_t out_above, std::uint8_t* __restrict in_row, std::uint8_t* __restrict out_row) {
  for (int k = 0; k < n; ++k) {
    const bool inside = bl[k] >= 0.5f;
    in_row[k] = static_cast<std::uint8_t>(-static_cast<std::uint8_t>(inside | (ph[k] < in_below)));
    out_row[k] = static_cast<std::uint8_t>(-static_cast<std::uint8_t>(!inside | (ph[k] > out_above)));
  }
}

}  // namespace

void BuildFieldsBanded(HullView& v, const cv::Mat& coverage, const cv::Mat& binary, std::uint8_t frame_value,
                       bool subpixel, double sigma) {
  const int w = binary.cols, h = binary.rows;
  const int wp = w + 2, hp = h + 2;
  // The padded images (a one-pixel frame of frame_value) are read through PaddedRow and
  // PaddedPatch, never copied whole.
  const bool frame_is_object = frame_value != 0;

  // ---- phi (fixed point) ----
  v.phi_stride = wp;
  const std::size_t phi_count = static_cast<std::size_t>(wp) * hp;  // every element is written below
  std::int16_t* const phi_q = [&] {
    v.phi_q.clear();
    if (std::int16_t* p = v.arena ? v.arena->AllocateArray<std::int16_t>(phi_count) : nullptr) return p;
    v.phi_q.resize(phi_count);
    return v.phi_q.data();
  }();
  const cv::Rect image_box = cv::boundingRect(binary);
  const bool has_mask = image_box.area() > 0;
  const cv::Rect box(image_box.x + 1, image_box.y + 1, image_box.width, image_box.height);  // padded
  const int far = wp + hp;  // no object: larger than any distance
  // Everywhere first the far formula: beyond the band box the distance to the mask exceeds
  // kFieldBandPx, and the Chebyshev distance to the box is the lower bound (integers:
  // (d - 0.5) * 16 = 16 d - 8). The boxes below overwrite what they cover.
  const int bx0 = has_mask ? box.x : 0, bx1 = has_mask ? box.x + box.width - 1 : 0;
  const int by0 = has_mask ? box.y : 0, by1 = has_mask ? box.y + box.height - 1 : 0;
  // In 16-bit integers (SSE2 has 16-bit min and max; the loops vectorise): distances clamped to
  // kFarClamp px, whose 16 d - 8 already exceeds kQuantisedMax. Per column, the Chebyshev
  // distance to the box along x (`far` without a mask) and the distance to the frame.
  static constexpr int kFarClamp = (kQuantisedMax + 8) / 16 + 1;
  auto clamp16 = [](int d) { return static_cast<std::int16_t>(std::min(d, static_cast<int>(kFarClamp))); };
  std::vector<std::int16_t> box_dx(wp), frame_dx(wp);
  for (int x = 0; x < wp; ++x) {
    box_dx[x] = clamp16(has_mask ? std::max(std::max(bx0 - x, x - bx1), 0) : far);
    frame_dx[x] = clamp16(frame_is_object ? std::min(x, wp - 1 - x) : far);
  }
  const std::int16_t* bdx = box_dx.data();
  const std::int16_t* fdx = frame_dx.data();
  for (int y = 0; y < hp; ++y) {
    std::int16_t* out = phi_q + static_cast<std::size_t>(y) * wp;
    const std::int16_t dy = clamp16(has_mask ? std::max(std::max(by0 - y, y - by1), 0) : far);
    const std::int16_t fy = clamp16(frame_is_object ? std::min(y, hp - 1 - y) : far);
    for (int x = 0; x < wp; ++x) {
      const std::int16_t d = std::min(std::max(bdx[x], dy), std::min(fy, fdx[x]));
      out[x] = std::min(static_cast<std::int16_t>(16 * d - 8), kQuantisedMax);
    }
  }
  const bool any_background = !frame_is_object || image_box != cv::Rect(0, 0, w, h) || cv::countNonZero(binary) < w * h;
  cv::Mat inside_d2;
  const cv::Rect inside_box = Clip(cv::Rect(box.x - 1, box.y - 1, box.width + 2, box.height + 2), wp, hp);
  if (has_mask) {
    // Outside: exact squared distances to the mask pixels (the frame is added below) within the
    // band box; beyond kFieldBandPx the same lower bound as the far formula.
    const cv::Rect band_box = Clip(cv::Rect(box.x - kFieldBandPx, box.y - kFieldBandPx, box.width + 2 * kFieldBandPx,
                                            box.height + 2 * kFieldBandPx),
                                   wp, hp);
    // The mask's pixels as features; the frame is not (an object frame's distance is added below).
    const cv::Mat feature = PaddedPatch(binary, 0, band_box);
    // Only distances up to kFieldBandPx are kept below (min with cap2), so the transform
    // stops there.
    cv::Mat outside_d2;
    SquaredDistanceTransform(feature, &outside_d2, kFieldBandPx);
    const cv::Mat inside_feature = PaddedPatch(binary, frame_value, inside_box) == 0;
    SquaredDistanceTransform(inside_feature, &inside_d2);
    const int cap2 = kFieldBandPx * kFieldBandPx;
    const DistanceQuantiser& quantiser = Quantiser();
    const std::int16_t* outside_q = quantiser.Table();  // s2 <= cap2 below, within the table
    std::vector<std::uint8_t> padded_row(wp);
    const std::uint8_t* p = padded_row.data();
    // Per column min(squared distance to the frame along x, cap2) (no multiplication per
    // pixel: SSE2 has no 32-bit one).
    std::vector<int> frame_x2(wp), s2_row(band_box.width);
    for (int x = 0; x < wp; ++x) frame_x2[x] = std::min(std::min(x, wp - 1 - x) * std::min(x, wp - 1 - x), cap2);
    for (int y = band_box.y; y < band_box.y + band_box.height; ++y) {
      PaddedRow(binary, frame_value, y, padded_row.data());
      const int* __restrict od = outside_d2.ptr<int>(y - band_box.y);
      int* __restrict s2 = s2_row.data();
      // The outside values, in a loop that vectorises: min(od, cap2) is already the far
      // formula's max(Chebyshev distance to the box, kFieldBandPx)^2 where they differ (in the
      // band box that distance is <= kFieldBandPx, and the exact distance to the mask, all in
      // the box, is >= it); with an object frame, at most the distance to the frame.
      if (frame_is_object) {
        const int frame_y = std::min(y, hp - 1 - y);
        const int frame_y2 = std::min(frame_y * frame_y, cap2);
        const int* __restrict fx2 = frame_x2.data() + band_box.x;
        for (int k = 0; k < band_box.width; ++k) s2[k] = std::min(od[k], std::min(fx2[k], frame_y2));
      } else {
        for (int k = 0; k < band_box.width; ++k) s2[k] = std::min(od[k], cap2);
      }
      std::int16_t* out = phi_q + static_cast<std::size_t>(y) * wp;
      // Mask pixels off the frame lie in inside_box (the frame's are set below).
      const bool frame_row = y == 0 || y == hp - 1;
      const int* inside_row = !frame_row && y >= inside_box.y && y < inside_box.y + inside_box.height
                                  ? inside_d2.ptr<int>(y - inside_box.y) - inside_box.x
                                  : nullptr;
      for (int x = band_box.x; x < band_box.x + band_box.width; ++x) {
        if (p[x] == 0)
          out[x] = outside_q[s2[x - band_box.x]];
        else if (inside_row && x != 0 && x != wp - 1)
          out[x] = any_background ? quantiser.Inside(inside_row[x]) : -kQuantisedMax;
      }
    }
  }
  if (frame_is_object) {
    // Frame pixels: within the inside box from its transform; elsewhere the pixel next to them
    // inside the image is background (it is not a mask pixel), so the distance is 1 (sqrt 2 at
    // the corners, whose 4-neighbours are frame).
    auto frame_pixel = [&](int x, int y) {
      std::int16_t& out = phi_q[static_cast<std::size_t>(y) * wp + x];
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
  v.phi_data = phi_q;

  // ---- band tiles ----
  // OpenCV's float Gaussian kernel: size round(8 sigma + 1) | 1. The band holds every pixel
  // within its radius + 3 px of a change (the margins reach at most about that far).
  const int kernel_radius = (static_cast<int>(std::lround(8.0 * sigma + 1.0)) | 1) / 2;
  const Band band = FindBand(coverage, frame_value, subpixel ? 1 + (kernel_radius + 3) / kTile : 1);
  // The padded rectangles of the band runs.
  std::vector<cv::Rect> run_rects;
  for (int ty = 0; ty < band.tiles_y; ++ty)
    for (const auto& [x0, x1] : band.runs[ty])
      run_rects.push_back(Clip(cv::Rect(x0, ty * kTile, x1 - x0, kTile), wp, hp));

  // Per band run (in the order of run_rects): the blurred patch that holds it and its right
  // and lower neighbours.
  std::vector<const HullView::BlurredPatch*> run_patch(run_rects.size(), nullptr);
  if (subpixel) {
    // The blurred mask on the band only: elsewhere phi is beyond the margins (the mask is
    // constant within 16 px), so Classify, the margins and the sets below never read it there.
    // The unit mask is converted where the blur of the runs reads it (a kernel radius around).
    // Blurred on the runs grown by one pixel: the cells of band pixels read their right and
    // lower neighbours.
    std::vector<cv::Rect> blur_rects;
    for (const cv::Rect& r : run_rects)
      blur_rects.push_back(Clip(cv::Rect(r.x - 1, r.y - 1, r.width + 2, r.height + 2), wp, hp));
    const std::vector<cv::Rect> run_blur_rects = blur_rects;
    // Each rectangle is blurred from a copy of it and the kernel's reach around it (clipped
    // where the image ends, which BORDER_REPLICATE then continues as the whole image's blur does).
    const int reach = kernel_radius + 1;
    auto grown = [&](const cv::Rect& r) {
      return Clip(cv::Rect(r.x - reach, r.y - reach, r.width + 2 * reach, r.height + 2 * reach), wp, hp);
    };
    // Rectangles merged while blurring their bounding box costs no more than blurring both, a
    // call costing about as much as blurring kBlurCallPx pixels (OpenCV builds its filter per
    // call; callgrind: ~20 k instructions a call, ~6 a pixel): a silhouette's band becomes its
    // box, the frame's band a few strips. Each merged rectangle is one patch (HullView).
    constexpr double kBlurCallPx = 3000.0;
    auto cost = [&](const cv::Rect& r) { return grown(r).area() + kBlurCallPx; };
    for (bool merged = true; merged;) {
      merged = false;
      for (std::size_t i = 0; i < blur_rects.size() && !merged; ++i)
        for (std::size_t j = i + 1; j < blur_rects.size(); ++j) {
          const cv::Rect both = blur_rects[i] | blur_rects[j];
          if (cost(both) <= cost(blur_rects[i]) + cost(blur_rects[j])) {
            blur_rects[i] = both;
            blur_rects.erase(blur_rects.begin() + static_cast<std::ptrdiff_t>(j));
            merged = true;
            break;
          }
        }
    }
    std::stable_sort(blur_rects.begin(), blur_rects.end(),
                     [](const cv::Rect& a, const cv::Rect& b) { return a.area() > b.area(); });
    v.blurred_storage.assign(blur_rects.size(), cv::Mat());
    v.blurred_patches.assign(blur_rects.size(), HullView::BlurredPatch{});
    cv::Mat unit, blurred_around;
    for (std::size_t i = 0; i < blur_rects.size(); ++i) {
      const cv::Rect& r = blur_rects[i];
      const cv::Rect around = grown(r);
      PaddedPatch(coverage, frame_value, around).convertTo(unit, CV_32F, 1.0 / 255.0);
      cv::GaussianBlur(unit, blurred_around, cv::Size(0, 0), sigma, sigma, cv::BORDER_REPLICATE);
      v.blurred_storage[i] = v.ArenaMat(r.size(), CV_32F);
      blurred_around(r - around.tl()).copyTo(v.blurred_storage[i]);  // in place: same size and type
      v.blurred_patches[i] = HullView::BlurredPatch{r.x, r.y, r.x + r.width, r.y + r.height,
                                                    v.blurred_storage[i].ptr<float>(0),
                                                    static_cast<int>(v.blurred_storage[i].step1())};
    }
    if (!v.blurred_patches.empty()) v.blurred_main = v.blurred_patches.front();
    for (std::size_t k = 0; k < run_rects.size(); ++k)
      for (std::size_t i = 0; i < blur_rects.size() && !run_patch[k]; ++i)
        if ((blur_rects[i] & run_blur_rects[k]) == run_blur_rects[k]) run_patch[k] = &v.blurred_patches[i];
    // Merging only grows rectangles, so each run's lies in one of them.
    for (const HullView::BlurredPatch* patch : run_patch)
      Require(patch != nullptr, "visual hull: a band run lies in no blurred patch (internal error)");
  }
  // Calls f(y, x0, x1, patch) for the band pixels of padded row y (x in [x0, x1)), row-major,
  // with the blurred patch that holds them (subpixel).
  std::vector<std::size_t> first_run_of_tile_row(band.tiles_y + 1, 0);
  for (int ty = 0; ty < band.tiles_y; ++ty)
    first_run_of_tile_row[ty + 1] = first_run_of_tile_row[ty] + band.runs[ty].size();
  auto for_band_patch_rows = [&](int y_begin, int y_end, auto&& f) {
    for (int y = y_begin; y < y_end; ++y) {
      const int ty = y / kTile;
      std::size_t k = first_run_of_tile_row[ty];
      for (const auto& [x0, x1] : band.runs[ty]) f(y, x0, x1, run_patch[k++]);
    }
  };
  // Padded pixel (x, y) of the blurred mask in `patch`.
  auto blurred_at = [](const HullView::BlurredPatch* patch, int x, int y) -> const float& {
    return patch->data[static_cast<std::ptrdiff_t>(y - patch->y0) * patch->stride + (x - patch->x0)];
  };
  if (subpixel) {
    // Margins (see BuildFieldsDense): only band pixels can raise them above 0.
    // In 1/16 px (the maxima of phi_q / 16.0 are those of phi_q, divided by 16 exactly).
    int worst_out_q = 0, worst_in_q = 0;
    for_band_patch_rows(0, hp, [&](int y, int x0, int x1, const HullView::BlurredPatch* patch) {
      RunMargins(phi_q + static_cast<std::size_t>(y) * v.phi_stride + x0, &blurred_at(patch, x0, y), x1 - x0,
                 &worst_out_q, &worst_in_q);
    });
    v.margin_out = worst_out_q / 16.0 + 1.41421357 + 1.0 / 16.0 + 1e-6;
    v.margin_in = worst_in_q / 16.0 + 1.41421357 + 1.0 / 16.0 + 1e-6;
  }

  // ---- outline sets (image coordinates) ----
  // S' and T' differ from the mask (S' = mask, T' = background) only on the band and the
  // pixels the 3x3 dilation reaches from it: they are kept over the band's bounding rectangle
  // grown by 2 px (`sets_box`), and read through the mask beyond.
  cv::Rect band_image_box;  // the band's bounding box in image coordinates
  for (const cv::Rect& r : run_rects) {
    const cv::Rect ir = Clip(r - cv::Point(1, 1), w, h);
    if (ir.area() <= 0) continue;
    band_image_box = band_image_box.area() > 0 ? (band_image_box | ir) : ir;
  }
  const cv::Rect sets_box =
      band_image_box.area() > 0
          ? Clip(cv::Rect(band_image_box.x - 2, band_image_box.y - 2, band_image_box.width + 4, band_image_box.height + 4), w, h)
          : cv::Rect();
  cv::Mat in_set = binary(sets_box).clone(), out_set = v.ArenaMat(sets_box.size(), CV_8UC1);
  cv::bitwise_not(in_set, out_set);  // in place: same size and type
  if (subpixel) {
    // phi_q / 16.0 < -margin_in  <=>  phi_q < ceil(-16 margin_in), and
    // phi_q / 16.0 > margin_out  <=>  phi_q > floor(16 margin_out) (scaling by 16 is exact).
    // Clamped to 16 bits, which changes no comparison: |phi_q| <= kQuantisedMax.
    const auto in_below = static_cast<std::int16_t>(std::max(std::ceil(-16.0 * v.margin_in), -32768.0));
    const auto out_above = static_cast<std::int16_t>(std::min(std::floor(16.0 * v.margin_out), 32767.0));
    for_band_patch_rows(1, hp - 1, [&](int py, int x0, int x1, const HullView::BlurredPatch* patch) {
      const int px0 = std::max(x0, 1), px1 = std::min(x1, wp - 1);
      if (px1 <= px0) return;
      std::uint8_t* irow = in_set.ptr<std::uint8_t>(py - 1 - sets_box.y) + (px0 - 1 - sets_box.x);
      std::uint8_t* orow = out_set.ptr<std::uint8_t>(py - 1 - sets_box.y) + (px0 - 1 - sets_box.x);
      RunSets(phi_q + static_cast<std::size_t>(py) * v.phi_stride + px0, &blurred_at(patch, px0, py), px1 - px0,
              in_below, out_above, irow, orow);
    });
    // Dilated over the whole box in one call: away from the band (16 px and more from a change
    // of the coverage) both sets equal the mask or its complement in a constant 3x3
    // neighbourhood, which the dilation leaves as it is; the box's frame (value 0 beyond it)
    // never raises a maximum.
    if (!in_set.empty()) {
      const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3));
      cv::dilate(in_set, in_set, kernel, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
      cv::dilate(out_set, out_set, kernel, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    }
  }
  // Pixel (x, y) of S' (complement false) or T' (true).
  auto in_sets = [&](const cv::Mat& local, bool complement, int x, int y) {
    if (sets_box.contains(cv::Point(x, y))) return local.at<std::uint8_t>(y - sets_box.y, x - sets_box.x) != 0;
    return (binary.at<std::uint8_t>(y, x) != 0) != complement;
  };
  // Outline pixels (see BuildFieldsDense), row-major: away from the band no pixel has a
  // 4-neighbour of the other class, so only the band and (with_edge) the image edge count.
  auto collect_outline = [&](const cv::Mat& local, bool complement, bool with_edge, std::vector<float>* out) {
    // Row y's pointers into `local` when the row and its neighbours are in it (the pixels of
    // sets_box shrunk by 1 px, with their 4-neighbours, are all in `local`).
    const std::uint8_t *row = nullptr, *up = nullptr, *down = nullptr;
    int y = 0;
    auto keep = [&](int x) {
      out->push_back(static_cast<float>(x));
      out->push_back(static_cast<float>(y));
    };
    auto test_generic = [&](int x) {
      if (!in_sets(local, complement, x, y)) return;
      const bool edge = y == 0 || y + 1 == h || x == 0 || x + 1 == w;
      if ((with_edge && edge) || (y > 0 && !in_sets(local, complement, x, y - 1)) ||
          (y + 1 < h && !in_sets(local, complement, x, y + 1)) || (x > 0 && !in_sets(local, complement, x - 1, y)) ||
          (x + 1 < w && !in_sets(local, complement, x + 1, y)))
        keep(x);
    };
    // Pixels x in [xa, xb) of row y, in order; where the pixel and its 4-neighbours lie in
    // `local` (0/255 bytes, never the image edge there) in chunks: a flag per pixel first (a
    // loop that vectorises), then the few outline pixels.
    auto test_range = [&](int xa, int xb) {
      int fa = xb, fb = xb;
      if (row) {
        fa = std::clamp(sets_box.x + 1, xa, xb);
        fb = std::clamp(sets_box.x + sets_box.width - 1, fa, xb);
      }
      for (int x = xa; x < fa; ++x) test_generic(x);
      constexpr int kChunk = 64;
      std::uint8_t flag[kChunk] = {};
      for (int c = fa; c < fb; c += kChunk) {
        const int n = std::min(kChunk, fb - c);
        const int l = c - sets_box.x;
        for (int k = 0; k < n; ++k)
          flag[k] = static_cast<std::uint8_t>(row[l + k] & ~(up[l + k] & down[l + k] & row[l + k - 1] & row[l + k + 1]));
        std::fill(flag + n, flag + kChunk, std::uint8_t{0});
        ForEachFlag(flag, n, [&](int k) { keep(c + k); });
      }
      for (int x = fb; x < xb; ++x) test_generic(x);
    };
    std::vector<std::pair<int, int>> spans;
    for (y = 0; y < h; ++y) {
      const int ly = y - sets_box.y;
      row = ly >= 1 && ly + 1 < sets_box.height ? local.ptr<std::uint8_t>(ly) : nullptr;
      up = row ? local.ptr<std::uint8_t>(ly - 1) : nullptr;
      down = row ? local.ptr<std::uint8_t>(ly + 1) : nullptr;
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
        if (x1 > std::max(x0, next)) test_range(std::max(x0, next), x1);
        next = std::max(next, x1);
      }
    }
  };
  collect_outline(in_set, false, true, &v.boundary_px);
  collect_outline(out_set, true, false, &v.background_boundary_px);
  v.outside_set = out_set;
  v.outside_set_box = sets_box;
  if (!subpixel) return;
  for (int y = 0; y < h; ++y) {
    if (y == 0 || y + 1 == h) {
      for (int x = 0; x < w; ++x)
        if (in_sets(in_set, false, x, y)) {
          v.edge_px.push_back(static_cast<float>(x));
          v.edge_px.push_back(static_cast<float>(y));
        }
      continue;
    }
    for (int x = 0; x < w; x += std::max(1, w - 1))
      if (in_sets(in_set, false, x, y)) {
        v.edge_px.push_back(static_cast<float>(x));
        v.edge_px.push_back(static_cast<float>(y));
      }
  }
  // Sub-cells the outline may cross: only cells with corners of both classes, all in the band.
  for_band_patch_rows(1, hp - 2, [&](int y, int x0, int x1, const HullView::BlurredPatch* patch) {
    AppendContourCells(v.blurred_storage[static_cast<std::size_t>(patch - v.blurred_patches.data())],
                       cv::Point(patch->x0, patch->y0), y, std::max(x0, 1), std::min(x1, wp - 2), &v.contour_x,
                       &v.contour_y);
  });
}

void AppendContourCells(const cv::Mat& blurred, cv::Point origin, int y, int x_begin, int x_end, std::vector<float>* xs,
                        std::vector<float>* ys) {
  constexpr int kSub = HullView::kContourSubdivision;
  double grid[kSub + 1][kSub + 1];
  const float* r0 = blurred.ptr<float>(y - origin.y);
  const float* r1 = blurred.ptr<float>(y + 1 - origin.y);
  // First, in chunks and in float (a loop that vectorises), which cells have corners on both
  // sides: for float corners, "lo < 0.5 + 1e-9 and hi >= 0.5 - 1e-9" in double is exactly
  // "lo <= 0.5f and hi >= 0.5f" (the floats next to 0.5 are 3e-8 and 6e-8 away).
  constexpr int kChunk = 64;
  std::uint8_t crossed[kChunk] = {};
  for (int chunk = x_begin; chunk < x_end; chunk += kChunk) {
    const int n = std::min(kChunk, x_end - chunk);
    const float* a0 = r0 + (chunk - origin.x);
    const float* a1 = r1 + (chunk - origin.x);
    for (int k = 0; k < n; ++k) {
      const float lo = std::min(std::min(a0[k], a0[k + 1]), std::min(a1[k], a1[k + 1]));
      const float hi = std::max(std::max(a0[k], a0[k + 1]), std::max(a1[k], a1[k + 1]));
      crossed[k] = static_cast<std::uint8_t>((lo <= 0.5f) & (hi >= 0.5f));
    }
    std::fill(crossed + n, crossed + kChunk, std::uint8_t{0});
    ForEachFlag(crossed, n, [&](int k) {
      const int x = chunk + k;
      const int i = x - origin.x;
      const double b00 = r0[i], b10 = r0[i + 1], b01 = r1[i], b11 = r1[i + 1];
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
    });
  }
}

}  // namespace fvg::recon_detail
