#include "fvg/recon/sphere_compression.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "fvg/core/error.h"
#include "fvg/core/progress.h"
#include "fvg/recon/sphere_grid.h"
#include "hull_internal.h"

namespace fvg {

CompressionMode ParseCompressionMode(const std::string& text) {
  if (text == "sphere-paper" || text == "paper") return CompressionMode::kPaper;
  if (text == "sphere" || text == "fast") return CompressionMode::kFast;
  throw Error("unknown sphere compression mode '" + text + "' (expected sphere or sphere-paper)");
}

std::string ToString(CompressionMode mode) { return mode == CompressionMode::kPaper ? "sphere-paper" : "sphere"; }

std::string ToString(CompressionTermination t) {
  switch (t) {
    case CompressionTermination::kRunning: return "running";
    case CompressionTermination::kAllFixedOrLost: return "all points fixed or lost";
    case CompressionTermination::kMaxIterations: return "maximum number of iterations reached";
  }
  return "?";
}

bool SphereCompressionOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (grid_resolution == 0 && ns <= 0) return fail("ns must be positive");
  if (grid_resolution != 0 && (grid_resolution < 2 || grid_resolution > 4096))
    return fail("grid_resolution must be 0 or in [2, 4096]");
  if (steps < 1) return fail("steps must be >= 1");
  if (rays_per_step < 0) return fail("rays_per_step must be >= 0");
  if (!(tolerance_px > 0.0 && tolerance_px < 1e6)) return fail("tolerance_px must be positive");
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  return true;
}

// Polar tables of one silhouette around the image of the centre c, per pseudo-angle bin k:
//  - rmax[k] bounds the distance from c's image of every image point that the hull test can
//    classify inside (directions in bin k): beyond it the view certifies "outside";
//  - rmin[k]: every image point closer than it (direction in bin k) is classified inside.
// Built from outline pixels (HullView::boundary_px / background_boundary_px) as disks of radius
// pad: the sub-pixel outline lies within margin + sqrt(2) + 0.54 px of a pixel centre of the
// other class, and the first point of a union of pixel squares along a direction lies on a
// square of an outline pixel (within sqrt(2)/2 of its centre). Valid in the image shrunk by
// pad (the frame outside the image may count as object); rmin needs c's image inside the
// silhouette and away from every background disk.
constexpr int kPolarBins = 1024;

struct PolarTable {
  bool valid = false;     // c in front of the camera and its image inside the certified rectangle
  Eigen::Vector3d hc;     // M c + m
  double cx = 0, cy = 0;  // image of c
  double r_rect = 0;      // distance from c's image to the certified rectangle's edge
  std::vector<float> r;   // per bin: rmin, rmax
  std::vector<float> r2;  // per bin: rmin^2, rmax^2 (rounded outward)
  double r_rect2 = 0;     // r_rect^2 (rounded inward)
};

// Monotone in the angle of (x, y), in [0, 4); no trigonometry.
inline double PseudoAngle(double x, double y) {
  const double a = std::abs(x) + std::abs(y);
  if (!(a > 0.0)) return 0.0;
  const double p = x / a;
  return y < 0.0 ? 3.0 + p : 1.0 - p;
}
inline int PolarBin(double x, double y) {
  const int k = static_cast<int>(PseudoAngle(x, y) * (kPolarBins / 4.0));
  return std::clamp(k, 0, kPolarBins - 1);
}

// Calls fill(bin) for every bin that directions to the disk (centre d from c's image, radius
// pad) can fall in; returns false when the disk holds c's image (every direction).
template <typename Fill>
bool ForDiskBins(double dx, double dy, double rho, double pad, Fill&& fill) {
  if (rho <= pad * 1.001 + 1e-9) return false;
  // Directions of the two tangents (rotations of d by -+asin(pad / rho)).
  const double s = pad / rho;
  const double c = std::sqrt(1.0 - s * s);
  const int lo = PolarBin(dx * c + dy * s, -dx * s + dy * c) - 1;
  int hi = PolarBin(dx * c - dy * s, dx * s + dy * c) + 1;
  if (hi < lo) hi += kPolarBins;
  for (int k = lo; k <= hi; ++k) fill((k + kPolarBins) % kPolarBins);
  return true;
}

void BuildPolarTable(const HullView& view, bool subpixel, const Eigen::Vector3d& center, PolarTable* table) {
  table->hc = view.M * center + view.m;
  table->valid = false;
  if (!(table->hc.z() > 1e-12)) return;
  table->cx = table->hc.x() / table->hc.z();
  table->cy = table->hc.y() / table->hc.z();
  // The first point of a union of unit squares along a direction lies on an outline pixel's
  // square, within sqrt(2)/2 of its centre; the rectangle keeps the frame's cells out.
  (void)subpixel;
  const double pad_out = 0.75;
  const double pad_in = 0.75;
  const double pad = 2.0;
  table->r_rect = std::min({table->cx - (pad - 0.5), view.width - 0.5 - pad - table->cx, table->cy - (pad - 0.5),
                            view.height - 0.5 - pad - table->cy});
  if (!(table->r_rect > 0.0)) return;
  table->valid = true;
  table->r.resize(2 * kPolarBins);
  float* r = table->r.data();
  for (int k = 0; k < kPolarBins; ++k) {
    r[2 * k] = static_cast<float>(table->r_rect * (1.0 - 1e-6));
    r[2 * k + 1] = 0.0f;
  }
  const std::size_t n_out = view.boundary_px.size() / 2;
  for (std::size_t j = 0; j < n_out; ++j) {
    const double dx = view.boundary_px[2 * j] - table->cx;
    const double dy = view.boundary_px[2 * j + 1] - table->cy;
    const double rho = std::sqrt(dx * dx + dy * dy);
    const float value = static_cast<float>((rho + pad_out) * (1.0 + 1e-6) + 1e-3);
    auto fill = [&](int k) { r[2 * k + 1] = std::max(r[2 * k + 1], value); };
    if (!ForDiskBins(dx, dy, rho, pad_out, fill))
      for (int k = 0; k < kPolarBins; ++k) fill(k);
  }
  // Inner extent: only when c's image is an object pixel away from every background disk.
  const int px = static_cast<int>(std::lround(table->cx));
  const int py = static_cast<int>(std::lround(table->cy));
  bool inner = view.outside_set.at<std::uint8_t>(py, px) == 0;
  const std::size_t n_in = view.background_boundary_px.size() / 2;
  for (std::size_t j = 0; j < n_in && inner; ++j) {
    const double dx = view.background_boundary_px[2 * j] - table->cx;
    const double dy = view.background_boundary_px[2 * j + 1] - table->cy;
    const double rho = std::sqrt(dx * dx + dy * dy);
    const float value = static_cast<float>(std::max(0.0, (rho - pad_in) * (1.0 - 1e-6) - 1e-3));
    inner = ForDiskBins(dx, dy, rho, pad_in, [&](int k) { r[2 * k] = std::min(r[2 * k], value); });
  }
  if (!inner)
    for (int k = 0; k < kPolarBins; ++k) r[2 * k] = 0.0f;
  table->r2.resize(2 * kPolarBins);
  for (int k = 0; k < kPolarBins; ++k) {
    const double rmin = r[2 * k], rmax = r[2 * k + 1];
    table->r2[2 * k] = static_cast<float>(rmin * rmin * (1.0 - 1e-6));
    table->r2[2 * k + 1] = static_cast<float>(rmax * rmax * (1.0 + 1e-6));
  }
  table->r_rect2 = table->r_rect * table->r_rect * (1.0 - 1e-9);
}

struct SphereCompression::Impl {
  std::shared_ptr<const VisualHullTest> hull_owner;
  const HullAccess::Impl* hull = nullptr;
  SphereCompressionOptions options;
  Eigen::Vector3d center;
  double radius = 0;
  std::shared_ptr<const SurfaceTopology> topology;
  int num_views = 0;

  // Per point.
  std::vector<Eigen::Vector3d> positions;
  std::vector<PointState> states;
  std::vector<double> t;        // distance from the centre (current position)
  std::vector<double> fine;     // paper: fine step after the first entry
  std::vector<int> block;       // paper: view that last showed the point outside (tested first)
  bool ignore_unseen = false;  // kIgnoreView: a point no view sees inside its image is outside
  // Fast mode.
  std::vector<PolarTable> tables;  // per view (also holds M_v c + m_v)
  std::vector<double> view_rows;   // per view M_v row-major (9 doubles)
  int hint_view = 0;               // view that rejected the previous ray last (tested first)
  double speed_hint = 0;           // largest image speed (px / m) at the previous ray's crossing
  std::size_t next_ray = 0;        // rays [0, next_ray) are solved

  double paper_min_step = 0;  // floor of the paper's coarse step (lost points must reach c)
  int iteration = 0;
  std::size_t active = 0;
  SphereCompressionSummary summary;

  Eigen::Vector3d PointAt(std::size_t i, double ti) const { return center + ti * topology->directions[i]; }

  // Inside every silhouette? Tests the point's blocking view first and remembers the rejecter.
  bool Inside(std::size_t i, const Eigen::Vector3d& p) {
    if (!hull->AbovePlane(p)) return false;  // below the support plane: no view needed
    const int first = block[i];
    bool seen = false;
    for (int k = 0; k < num_views; ++k) {
      const int v = (first + k) % num_views;
      const HullView& view = hull->views[v];
      ++summary.projections_tested;
      const ViewTest r = hull->Classify(view, view.M * p + view.m, nullptr);
      if (!hull->CountsAsInside(r)) {
        block[i] = v;
        return false;
      }
      seen = seen || r == ViewTest::kInside;
    }
    return seen || !ignore_unseen;
  }

  void Fix(std::size_t i, double ti) {
    t[i] = ti;
    positions[i] = PointAt(i, ti);
    states[i] = PointState::kFixed;
    --active;
    ++summary.points_fixed;
  }
  void Lose(std::size_t i) {
    t[i] = 0.0;
    positions[i] = center;
    states[i] = PointState::kLost;
    --active;
    ++summary.points_lost;
  }

  void PaperMove(std::size_t i) {
    if (states[i] == PointState::kMoving) {
      const double step = std::max(t[i] / options.steps, paper_min_step);
      const double next = t[i] - step;
      if (next <= 0.0) return Lose(i);
      if (Inside(i, PointAt(i, next))) {
        // First entry: back one step (stay at t) and continue with the fine step.
        const Eigen::Vector3d p = PointAt(i, t[i]);
        const Eigen::Vector3d toward = -topology->directions[i];
        double pixels_per_metre = 0;
        for (const HullView& view : hull->views) {
          const Eigen::Vector3d h0 = view.M * p + view.m;
          if (h0.z() > 1e-12) pixels_per_metre = std::max(pixels_per_metre, HullAccess::Impl::ImageSpeed(h0, view.M * toward));
        }
        fine[i] = pixels_per_metre > 0 ? options.tolerance_px / pixels_per_metre : paper_min_step;
        if (fine[i] >= step) return Fix(i, next);  // the coarse step was already fine enough
        states[i] = PointState::kEntered;
      } else {
        t[i] = next;
        positions[i] = PointAt(i, next);
      }
    } else {  // kEntered: fine steps until the second entry
      const double next = t[i] - fine[i];
      if (next <= 0.0) return Lose(i);
      if (Inside(i, PointAt(i, next))) return Fix(i, next);
      t[i] = next;
      positions[i] = PointAt(i, next);
    }
  }

  // ---- Fast mode: each ray solved in one go (see the header and docs/reconstruction.md) ----

  // Ray c + t u in view v with its polar tables: the image of the point minus the image of c is
  // t q / (hc.z (hc.z + t hu.z)), a fixed direction q at distance r(t) = t |q| / (a + t b),
  // increasing with t (a = hc.z^2, b = hc.z hu.z). Tests are division-free comparisons of r(t).
  // Squared radii avoid square roots: r(t) < R <=> t^2 |q|^2 < R^2 (a + t b)^2 for a + t b > 0.
  struct RayView {
    double qn2, a, b;           // |q|^2, hc.z^2, hc.z hu.z
    double rmin2, rmax2, rect2;  // squared table radii (rect2 < 0: no table)
    bool Inside(double t) const {  // certified inside
      const double depth = a + t * b;
      return depth > 0.0 && t * t * qn2 < rmin2 * depth * depth;
    }
    bool Outside(double t) const {  // certified outside (beyond rmax, inside the rectangle)
      const double depth = a + t * b;
      const double lhs = t * t * qn2;
      const double d2 = depth * depth;
      return depth > 0.0 && lhs > rmax2 * d2 && lhs <= rect2 * d2;
    }
    double OutsideFrom() const {  // smallest t with r(t) = rmax (when Outside(t) for some t)
      const double rmax = std::sqrt(rmax2);
      return rmax * a / (std::sqrt(qn2) - rmax * b) * (1.0 + 1e-12);
    }
    double Speed2(double t) const {  // |d image / d t|^2 (pixels per metre, squared)
      const double depth = a + t * b;
      const double d2 = depth * depth;
      return qn2 * a * a / (d2 * d2);
    }
  };
  void MakeRayView(int v, const double* hu, RayView* ray) {
    const PolarTable& table = tables[v];
    const Eigen::Vector3d& hc = table.hc;
    const double qx = hu[0] * hc.z() - hc.x() * hu[2];
    const double qy = hu[1] * hc.z() - hc.y() * hu[2];
    ray->qn2 = qx * qx + qy * qy;
    ray->a = hc.z() * hc.z();
    ray->b = hc.z() * hu[2];
    if (!table.valid || !(ray->qn2 > 1e-24 * ray->a * ray->a)) {
      ray->rmin2 = 0.0;
      ray->rmax2 = 0.0;
      ray->rect2 = -1.0;
      return;
    }
    const float* r = &table.r2[2 * PolarBin(qx, qy)];
    ray->rmin2 = r[0];
    ray->rmax2 = r[1];
    ray->rect2 = table.r_rect2;
  }

  // Solves ray i: certified jumps (polar tables, then distance-field safe steps), steps of at
  // least min_step where nothing is certified, then bisection of the entering bracket with only
  // the views that are not certified inside over the whole bracket.
  void SolveRay(std::size_t i) {
    const Eigen::Vector3d& u = topology->directions[i];
    const int nv = num_views;
    // All views at once, structure of arrays (plain loops the compiler vectorises): hu = M_v u
    // and the ray's polar-table view.
    double hu[64][3];
    RayView rays[64];
    const double ux = u.x(), uy = u.y(), uz = u.z();
    for (int v = 0; v < nv; ++v) {
      const double* M = &view_rows[9 * v];
      hu[v][0] = M[0] * ux + M[1] * uy + M[2] * uz;
      hu[v][1] = M[3] * ux + M[4] * uy + M[5] * uz;
      hu[v][2] = M[6] * ux + M[7] * uy + M[8] * uz;
    }
    for (int v = 0; v < nv; ++v) MakeRayView(v, hu[v], &rays[v]);
    summary.table_lookups += static_cast<std::uint64_t>(nv);
    Eigen::Vector3d h0[64];
    double phi[64];
    ViewTest result[64];
    bool certified_inside[64];
    double t_cur = t[i];
    double t_out = t_cur;  // known outside (the verified sphere, then certified or tested)
    if (hull->has_plane) {
      // Below the support plane is outside: start where the ray comes up through it (the
      // centre is above it, so everything nearer the centre is above too).
      const double rise = hull->plane_normal.dot(u);
      const double height_c = hull->plane_normal.dot(center) + hull->plane_offset;
      if (rise < 0.0 && t_cur * -rise > height_c) {
        t_cur = height_c / -rise;
        t_out = t_cur * (1.0 + 1e-12);
      }
    }
    int b = hint_view;
    // Probe step where nothing is certified: 2 tolerances, but at least 1 pixel (the bisection
    // below reaches any finer tolerance in log steps instead of linear ones).
    const double min_step = std::max(2.0 * options.tolerance_px, 1.0) / (1.3 * speed_hint);
    auto eval = [&](int v) {
      const Eigen::Vector3d& hc = tables[v].hc;
      h0[v] = Eigen::Vector3d(hc.x() + t_cur * hu[v][0], hc.y() + t_cur * hu[v][1], hc.z() + t_cur * hu[v][2]);
      ++summary.projections_tested;
      result[v] = hull->Classify(hull->views[v], h0[v], &phi[v]);
      return !hull->CountsAsInside(result[v]);
    };
    auto safe_step = [&](int v) {
      if (result[v] != ViewTest::kOutside) return 0.0;
      const Eigen::Vector3d h1(-hu[v][0], -hu[v][1], -hu[v][2]);
      return HullAccess::Impl::SafeStepFromImageDistance(h0[v], h1, hull->SafeImageDistance(hull->views[v], phi[v]));
    };
    for (;;) {

      if (rays[b].Outside(t_cur)) {  // certified outside down to OutsideFrom
        t_cur = rays[b].OutsideFrom();
        t_out = t_cur;
      }
      if (!(t_cur > 0.0)) {
        hint_view = b;
        return Lose(i);
      }
      certified_inside[b] = false;
      if (eval(b)) {  // outside b: its safe step, at least min_step
        t_out = t_cur;
        t_cur -= std::max(safe_step(b), min_step);
        continue;
      }
      bool seen = result[b] == ViewTest::kInside;
      int rejecter = -1;
      bool table_rejected = false;
      for (int k = 1; k < nv; ++k) {
        const int v = b + k < nv ? b + k : b + k - nv;

        certified_inside[v] = rays[v].Inside(t_cur);
        if (certified_inside[v]) {
          seen = true;
          continue;
        }
        if (rays[v].Outside(t_cur)) {
          rejecter = v;
          table_rejected = true;
          break;
        }
        if (eval(v)) {
          rejecter = v;
          break;
        }
        seen = seen || result[v] == ViewTest::kInside;
      }
      if (rejecter >= 0) {
        b = rejecter;
        if (!table_rejected) {
          t_out = t_cur;
          t_cur -= std::max(safe_step(b), min_step);
        }
        continue;  // a table rejection jumps at the top of the loop
      }
      if (!seen && ignore_unseen) {  // no view sees the point inside its image: outside
        t_out = t_cur;
        t_cur -= min_step;
        continue;
      }
      break;  // inside every silhouette
    }
    hint_view = b;
    // Bracket [t_in, t_out]: views certified inside over the whole bracket (polar table, or
    // inside budget from the distance field moving outward) need no further test.
    double t_in = t_cur;
    if (!(t_out > t_in)) return Fix(i, t_in);
    double speed_max = 0.0;
    std::uint64_t check = 0;
    bool skipped_inside = false;
    for (int v = 0; v < nv; ++v) {
      if (tables[v].hc.z() + t_in * hu[v][2] > 1e-12 * std::abs(tables[v].hc.z()))
        speed_max = std::max(speed_max, rays[v].Speed2(t_in));
      if (certified_inside[v]) {
        if (rays[v].Inside(t_out)) {
          skipped_inside = true;
          continue;
        }
      } else if (result[v] == ViewTest::kInside) {
        const HullView& view = hull->views[v];
        const double d = hull->subpixel ? (-phi[v] - view.margin_in) * 0.70710678118654752 * (16.0 / 17.0) * (1.0 - 1e-9)
                                        : -phi[v] - 0.9143 - 1.0 / 16.0;
        const Eigen::Vector3d h1(hu[v][0], hu[v][1], hu[v][2]);
        if (d > 0.0 && HullAccess::Impl::SafeStepFromImageDistance(h0[v], h1, d) >= t_out - t_in) {
          skipped_inside = true;
          continue;
        }
      }
      check |= std::uint64_t{1} << v;
    }
    speed_max = std::sqrt(speed_max);  // the loop took squares
    if (speed_max > 0.0) speed_hint = speed_max;
    const double width_limit = 2.0 * options.tolerance_px / (1.02 * std::max(speed_max, 1e-300));
    while (t_out - t_in > width_limit) {
      t_cur = 0.5 * (t_in + t_out);
      bool inside = true;
      bool seen = skipped_inside;
      for (int k = 0; k < nv && inside; ++k) {
        const int v = b + k < nv ? b + k : b + k - nv;
        if (!(check >> v & 1)) continue;
        if (rays[v].Inside(t_cur)) {
          seen = true;
          continue;
        }
        if (rays[v].Outside(t_cur) || eval(v)) {
          inside = false;
          b = v;
          break;
        }
        seen = seen || result[v] == ViewTest::kInside;
      }
      if (inside && (seen || !ignore_unseen)) t_in = t_cur;
      else t_out = t_cur;
    }
    Fix(i, 0.5 * (t_in + t_out));
  }
};

SphereCompression::SphereCompression(std::shared_ptr<const VisualHullTest> hull, const Eigen::Vector3d& center,
                                     double radius, const SphereCompressionOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Stopwatch watch;
  std::string why;
  Require(options.Check(&why), "sphere compression options: ", why);
  Require(hull != nullptr, "sphere compression: no visual hull test");
  Require(center.allFinite(), "sphere compression: centre is not finite");
  Require(radius > 0.0 && std::isfinite(radius), "sphere compression: radius must be positive and finite");
  Require(hull->NumViews() <= 64, "sphere compression: at most 64 views are supported");
  Require(hull->AboveSupportPlane(center), "sphere compression: the centre is below the support plane");
  Impl& m = *impl_;
  m.hull_owner = std::move(hull);
  m.hull = &HullAccess::Get(*m.hull_owner);
  m.options = options;
  m.center = center;
  m.radius = radius;
  m.num_views = static_cast<int>(m.hull->views.size());
  const int n = options.grid_resolution > 0 ? options.grid_resolution : CubeSphereResolutionForCount(options.ns);
  m.topology = MakeSharedCubeSphereTopology(n);
  const std::size_t count = m.topology->size();
  m.positions.resize(count);
  for (std::size_t i = 0; i < count; ++i) m.positions[i] = center + radius * m.topology->directions[i];
  m.states.assign(count, PointState::kMoving);
  m.t.assign(count, radius);
  m.fine.assign(count, 0.0);
  m.block.assign(count, 0);
  m.active = count;
  // Floor of the paper's coarse step: the tolerance at the centre's scale (largest f / depth).
  double pixels_per_metre = 0.0;
  for (const HullView& view : m.hull->views) {
    const double depth = view.camera.Depth(center);
    if (depth > 0) pixels_per_metre = std::max(pixels_per_metre, std::max(view.camera.intrinsics.fx, view.camera.intrinsics.fy) / depth);
  }
  m.ignore_unseen = m.hull->options.outside_image == OutsideImagePolicy::kIgnoreView;
  if (options.mode == CompressionMode::kFast) {
    m.tables.resize(m.num_views);
    for (const HullView& view : m.hull->views)
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) m.view_rows.push_back(view.M(r, c));
    for (int v = 0; v < m.num_views; ++v) BuildPolarTable(m.hull->views[v], m.hull->subpixel, center, &m.tables[v]);
    // First ray's minimum step: the largest image speed at the sphere's nearest approach to a camera.
    double speed = 0.0;
    for (const HullView& view : m.hull->views) {
      const double depth = view.camera.Depth(center) - radius;
      const double f = std::max(view.camera.intrinsics.fx, view.camera.intrinsics.fy);
      speed = std::max(speed, depth > 1e-9 ? f / depth : f / (1e-3 * radius));
    }
    m.speed_hint = speed > 0 ? speed : 1.0 / radius;
  }
  m.paper_min_step = pixels_per_metre > 0 ? options.tolerance_px / pixels_per_metre : radius * 1e-4;
  m.summary.mode = options.mode;
  m.summary.points_total = count;
  m.summary.points_moving = count;
  m.summary.time_ms = watch.ElapsedMs();
}

SphereCompression::~SphereCompression() = default;

bool SphereCompression::Step() {
  Impl& m = *impl_;
  if (m.summary.Finished()) return false;
  Stopwatch watch;
  if (m.active > 0) {
    const std::size_t count = m.states.size();
    if (m.options.mode == CompressionMode::kPaper) {
      for (std::size_t i = 0; i < count; ++i)
        if (m.states[i] == PointState::kMoving || m.states[i] == PointState::kEntered) m.PaperMove(i);
    } else {
      // Rays in grid order (neighbours share their rejecting view), rays_per_step per
      // iteration (0: all).
      const std::size_t chunk = m.options.rays_per_step > 0 ? static_cast<std::size_t>(m.options.rays_per_step) : count;
      const std::size_t end = std::min(count, m.next_ray + chunk);
      for (std::size_t i = m.next_ray; i < end; ++i)
        if (m.states[i] == PointState::kMoving) m.SolveRay(i);
      m.next_ray = end;
    }
    ++m.iteration;
  }
  m.summary.iterations = m.iteration;
  m.summary.points_moving = m.active;
  if (m.active == 0) {
    m.summary.termination = CompressionTermination::kAllFixedOrLost;
  } else if (m.iteration >= m.options.max_iterations) {
    m.summary.termination = CompressionTermination::kMaxIterations;
  }
  m.summary.time_ms += watch.ElapsedMs();
  if (m.summary.Finished()) {
    std::ostringstream os;
    os << ToString(m.summary.termination) << " after " << m.iteration << " iterations: " << m.summary.points_fixed
       << " fixed, " << m.summary.points_lost << " lost, " << m.summary.points_moving << " still moving";
    m.summary.message = os.str();
    return false;
  }
  return true;
}

bool SphereCompression::Done() const { return impl_->summary.Finished(); }

std::shared_ptr<const SurfaceSnapshot> SphereCompression::Snapshot() const {
  const Impl& m = *impl_;
  auto s = std::make_shared<SurfaceSnapshot>();
  s->iteration = m.iteration;
  s->final = m.summary.Finished();
  s->center = m.center;
  s->topology = m.topology;
  s->positions = m.positions;
  s->states = m.states;
  if (m.options.compute_normals) {
    const std::size_t count = m.positions.size();
    s->normals.resize(count);
    std::vector<bool> usable(count);
    for (std::size_t i = 0; i < count; ++i) usable[i] = m.states[i] == PointState::kFixed;
    for (std::size_t i = 0; i < count; ++i) {
      const Eigen::Vector3d& radial = m.topology->directions[i];
      s->normals[i] = usable[i] ? GridNormal(*m.topology, m.positions, static_cast<int>(i), usable, radial) : radial;
    }
  }
  return s;
}

SphereCompressionSummary SphereCompression::Run(
    const std::function<void(std::shared_ptr<const SurfaceSnapshot>)>& on_snapshot) {
  if (on_snapshot && impl_->iteration == 0) on_snapshot(Snapshot());
  while (Step()) {
    if (on_snapshot) on_snapshot(Snapshot());
  }
  if (on_snapshot) on_snapshot(Snapshot());
  return impl_->summary;
}

const SphereCompressionSummary& SphereCompression::Summary() const { return impl_->summary; }
std::shared_ptr<const SurfaceTopology> SphereCompression::Topology() const { return impl_->topology; }
const Eigen::Vector3d& SphereCompression::Center() const { return impl_->center; }
double SphereCompression::Radius() const { return impl_->radius; }
int SphereCompression::Iteration() const { return impl_->iteration; }
const std::vector<Eigen::Vector3d>& SphereCompression::Positions() const { return impl_->positions; }
const std::vector<PointState>& SphereCompression::States() const { return impl_->states; }
const std::vector<double>& SphereCompression::Distances() const { return impl_->t; }

std::shared_ptr<const SurfaceSnapshot> CompressSphere(std::shared_ptr<const VisualHullTest> hull,
                                                      const Eigen::Vector3d& center, double radius,
                                                      const SphereCompressionOptions& options,
                                                      SphereCompressionSummary* summary) {
  SphereCompression compression(std::move(hull), center, radius, options);
  compression.Run();
  if (summary) *summary = compression.Summary();
  return compression.Snapshot();
}

}  // namespace fvg
