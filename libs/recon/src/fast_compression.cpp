// Sphere compression, fast mode (CompressionMode::kFast, fvg/recon/sphere_compression.h): each
// ray solved in one go. A vectorised pass over blocks of rays reads every view's polar table
// (polar_table.h) and finds, per ray, where one view proves the outer part of the ray outside
// and which views prove it inside; SolveRay walks down from there with only the other views
// (table jumps, distance-field safe steps, probe steps) and bisects the entering bracket.
// docs/reconstruction.md describes the method and its guarantees.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "compression_rays.h"
#include "polar_table.h"

namespace fvg {
namespace {

// A table band (rmin, rmax) this narrow (px) has the boundary right at t_hi (SolveRay).
constexpr double kNarrowBandPx = 1.5;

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

class FastCompression final : public CompressionAlgorithm {
  struct Lane;  // a lane's work space (below)

 public:
  explicit FastCompression(CompressionRays& rays);
  const std::vector<PolarTable>* PolarTables() const override { return &tables_; }

  void Iterate() override {
    // Rays in grid order (neighbours share their rejecting view), rays_per_step per iteration
    // (0: all), in lanes of kLane consecutive rays solved in parallel. Each lane carries its
    // own hints from ray to ray, starting from the first ray's (the smallest minimum step), so
    // the surface does not depend on the threads or on rays_per_step.
    const std::size_t count = rays_.states.size();
    const std::size_t step =
        rays_.options.rays_per_step > 0 ? static_cast<std::size_t>(rays_.options.rays_per_step) : count;
    const std::size_t end = std::min(count, next_ray_ + step);
    const std::size_t first_lane = next_ray_ / kLane, last_lane = (end + kLane - 1) / kLane;
    std::vector<LaneCounts> counts(last_lane - first_lane);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(first_lane, last_lane, 1),
                      [&](const tbb::blocked_range<std::size_t>& lanes) {
                        RayBlock block;
                        for (std::size_t lane = lanes.begin(); lane < lanes.end(); ++lane) {
                          Lane state{block, lane_hints_[lane], counts[lane - first_lane]};
                          const std::size_t lane_end = std::min(end, (lane + 1) * kLane);
                          for (std::size_t begin = std::max(next_ray_, lane * kLane); begin < lane_end; begin += kBlock) {
                            const std::size_t block_end = std::min(lane_end, begin + kBlock);
                            PrepareBlock(state, begin, block_end);
                            for (std::size_t i = begin; i < block_end; ++i)
                              if (rays_.states[i] == PointState::kMoving) SolveRay(state, i, static_cast<int>(i - begin));
                          }
                        }
                      });
    for (const LaneCounts& c : counts) {
      rays_.summary.projections_tested += c.projections;
      rays_.summary.table_lookups += c.table_lookups;
      rays_.summary.points_fixed += c.fixed;
      rays_.summary.points_lost += c.lost;
      rays_.active -= c.fixed + c.lost;
    }
    next_ray_ = end;
  }

 private:
  // Ray c + t u (one ray while SolveRay and Bisect work on it) in each view; an entry is set
  // only for the views set up (hu, polar) or tested (the others) for this ray.
  struct RayInViews {
    double hu[64][3];           // M_v u
    RayView polar[64];          // the ray against view v's polar table
    Eigen::Vector3d h0[64];     // M_v x + m_v at the last position tested in view v
    double phi[64];             // its field value (Classify)
    ViewTest result[64];        // its class
    bool certified_inside[64];  // the table certified it inside there
  };

  // Per block of rays [begin, end), from every view's polar table: per ray, the lowest t_hi
  // such that one view (the decider) certifies all of (t_hi, t0] outside, the views that
  // certify the whole ray inside up to t_hi (inactive: SolveRay never looks at them), and the
  // largest image speed at t_hi. Plain loops over the block's rays, one view at a time,
  // without branches: the compiler vectorises them, and target_clones adds AVX-512 and
  // AVX2/FMA builds of this function, picked at load time where the CPU has them (the
  // project's flags stay generic x86-64).
  FVG_CLONES_V4_V3 void PrepareBlock(Lane& lane, std::size_t begin, std::size_t end) {
    RayBlock& blk = lane.block;
    const int n = static_cast<int>(end - begin);
    const int nv = rays_.num_views;
    blk.sigma_in.resize(static_cast<std::size_t>(nv) * kBlock);
    blk.qn.resize(static_cast<std::size_t>(nv) * kBlock);
    blk.b.resize(static_cast<std::size_t>(nv) * kBlock);
    blk.bins.resize(static_cast<std::size_t>(nv) * kBlock);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (int j = 0; j < n; ++j) {
      const Eigen::Vector3d& u = rays_.topology->directions[begin + j];
      blk.ux[j] = static_cast<float>(u.x());
      blk.uy[j] = static_cast<float>(u.y());
      blk.uz[j] = static_cast<float>(u.z());
      double t_start = rays_.t[begin + j];
      if (rays_.hull->has_plane) {
        // Below the support plane is outside: start where the ray comes up through it (the
        // centre is above it, so everything nearer the centre is above too).
        const double rise = rays_.hull->plane_normal.dot(u);
        const double height_c = rays_.hull->plane_normal.dot(rays_.center) + rays_.hull->plane_offset;
        if (rise < 0.0 && t_start * -rise > height_c) t_start = height_c / -rise;
      }
      // Outside the bounding ball is outside too: start where the ray leaves it (the centre is
      // inside it).
      if (rays_.hull->has_ball) t_start = std::min(t_start, rays_.hull->BallExit(rays_.center, u));
      blk.t0[j] = t_start;
      blk.t0f[j] = static_cast<float>(t_start * (1.0 - 1e-6));
      blk.s_best[j] = 0.0f;
      blk.decider[j] = -1;
      blk.active[j] = 0;
      blk.speed2[j] = 0.0f;
    }
    const float* __restrict ux = blk.ux;
    const float* __restrict uy = blk.uy;
    const float* __restrict uz = blk.uz;
    for (int v = 0; v < nv; ++v) {
      const ViewCoefficients& c = coefficients_[v];
      float* __restrict sigma_in_view = &blk.sigma_in[static_cast<std::size_t>(v) * kBlock];
      float* __restrict qn = &blk.qn[static_cast<std::size_t>(v) * kBlock];
      float* __restrict bb = &blk.b[static_cast<std::size_t>(v) * kBlock];
      int* __restrict bins = &blk.bins[static_cast<std::size_t>(v) * kBlock];
      if (!c.valid) {  // no table: never certified
        for (int j = 0; j < n; ++j) {
          bins[j] = -1;
          sigma_in_view[j] = nan;
          qn[j] = 0.0f;
          bb[j] = 0.0f;
        }
        continue;
      }
      const float q_min = c.q_min;
      for (int j = 0; j < n; ++j) {
        const float qx = c.ax[0] * ux[j] + c.ax[1] * uy[j] + c.ax[2] * uz[j];
        const float qy = c.ay[0] * ux[j] + c.ay[1] * uy[j] + c.ay[2] * uz[j];
        bb[j] = c.bz[0] * ux[j] + c.bz[1] * uy[j] + c.bz[2] * uz[j];
        const float root = std::sqrt(qx * qx + qy * qy);  // (-fno-math-errno: vectorised)
        // A ray that hardly moves in the image (direction unknown) is not certified.
        qn[j] = root > q_min ? root : 0.0f;
        // PolarBin without branches.
        const float sum = std::abs(qx) + std::abs(qy);
        const float ratio = qx / (sum > 0.0f ? sum : 1.0f);
        const float pseudo = qy < 0.0f ? 3.0f + ratio : 1.0f - ratio;
        const float scaled = std::min(std::max(pseudo * (kPolarBins / 4.0f), 0.0f), kPolarBins - 1.0f);
        bins[j] = root > q_min ? static_cast<int>(scaled) : -1;
      }
      {  // the gather
        const PolarTable::InverseRadii* __restrict table_r = tables_[v].inv_r.data();
        PolarTable::InverseRadii* __restrict gathered = blk.inv_r;
        const int* __restrict bin_of = bins;
        for (int j = 0; j < n; ++j) gathered[j] = table_r[bin_of[j] < 0 ? 0 : bin_of[j]];
      }
      lane.counts.table_lookups += static_cast<std::uint64_t>(n);
      const float a = c.a, inv_a = c.inv_a;
      const float q_error = c.q_error, b_error = c.b_error;
      const float r_rect = static_cast<float>(tables_[v].r_rect);
      const PolarTable::InverseRadii* __restrict inv_r = blk.inv_r;
      const float* __restrict t0 = blk.t0f;
      float* __restrict s_best = blk.s_best;
      int* __restrict decider = blk.decider;
      for (int j = 0; j < n; ++j) {
        // In s = 1 / t: r(t) = t |q| / (a + t b) < R <=> s > (|q| - R b) / (R a) =: sigma(R),
        // for positive depths (r grows with t while a + t b > 0, and is infinite where it
        // reaches 0). Certified inside for s > sigma(rmin), outside for s < sigma(rmax) (while
        // r <= r_rect). Multiplications only (1 / R from the table); rmin = 0 or rmax = 0 give
        // +inf as they should. |q| and b are taken at the ends of their rounding intervals
        // that make a certificate harder, and each sigma moves by 1e-5 of its terms the same
        // way (float: 6e-8 per operation).
        const float q = qn[j], b = bb[j];
        const float q_hi = q + q_error, q_lo = q - q_error;
        const float b_lo = b - b_error, b_hi = b + b_error;
        const float inv_rmin = inv_r[j].inv_rmin, inv_rmax = inv_r[j].inv_rmax;
        const float sigma_in = (q_hi * inv_rmin - b_lo) * inv_a + 1e-5f * (q_hi * inv_rmin + std::abs(b) + b_error) * inv_a;
        sigma_in_view[j] = q > 0.0f ? sigma_in : nan;
        const float sigma_out = (q_lo * inv_rmax - b_hi) * inv_a - 1e-5f * (q_lo * inv_rmax + std::abs(b) + b_error) * inv_a;
        // (1 / sigma_out, t0] is certified when t0 is in front of the camera and r(t0) <= r_rect.
        const float depth0 = (a + t0[j] * b - t0[j] * b_error) * (1.0f - 1e-5f);
        const bool in_rect = (depth0 > 0.0f) & (t0[j] * q_hi <= r_rect * depth0);
        const bool covers = (q > 0.0f) & in_rect & (sigma_out * t0[j] > 1.0f + 1e-5f) & (sigma_out > s_best[j]);
        s_best[j] = covers ? sigma_out : s_best[j];
        decider[j] = covers ? v : decider[j];
      }
    }
    for (int j = 0; j < n; ++j) {
      // (1 / s_best, t0] is certified; t_hi is rounded up, s_lo down.
      blk.t_hi[j] = blk.decider[j] >= 0 ? 1.0 / blk.s_best[j] * (1.0 + 1e-6) : blk.t0[j];
      blk.t_hif[j] = static_cast<float>(blk.t_hi[j]);
      blk.s_lo[j] = static_cast<float>(1.0 / blk.t_hi[j] * (1.0 - 1e-6));
    }
    for (int v = 0; v < nv; ++v) {
      const float a = coefficients_[v].a;
      const float* __restrict sigma_in = &blk.sigma_in[static_cast<std::size_t>(v) * kBlock];
      const float* __restrict qn = &blk.qn[static_cast<std::size_t>(v) * kBlock];
      const float* __restrict bb = &blk.b[static_cast<std::size_t>(v) * kBlock];
      const float* __restrict t_hi = blk.t_hif;
      const float* __restrict s_lo = blk.s_lo;
      float* __restrict speed2 = blk.speed2;
      std::uint64_t* __restrict active = blk.active;
      const std::uint64_t bit = std::uint64_t{1} << v;
      for (int j = 0; j < n; ++j) {
        // Image speed q a / depth^2 at t_hi (the bisection's pixel-equivalent).
        const float depth = a + t_hi[j] * bb[j];
        const float speed_q = qn[j] * a / (depth > 0.0f ? depth * depth : 1.0f);
        const float speed = depth > 0.0f ? speed_q : 0.0f;
        speed2[j] = std::max(speed2[j], speed * speed);
      }
      // Inactive: certified inside for every s >= s_lo, i.e. every t <= t_hi.
      for (int j = 0; j < n; ++j) active[j] |= sigma_in[j] < s_lo[j] ? 0 : bit;
    }
  }

  // Solves ray i (block entry j): from t_hi down, only the block's active views are tested:
  // certified jumps (polar tables, then distance-field safe steps), steps of at least min_step
  // where nothing is certified, then bisection of the entering bracket with only the views
  // that are not certified inside over the whole bracket.
  void SolveRay(Lane& lane, std::size_t i, int j) {
    const RayBlock& blk = lane.block;
    int& hint_view = lane.hints.view;
    const Eigen::Vector3d& u = rays_.topology->directions[i];
    RayInViews views;
    auto& hu = views.hu;
    auto& polar = views.polar;
    auto& h0 = views.h0;
    auto& phi = views.phi;
    auto& result = views.result;
    auto& certified_inside = views.certified_inside;
    std::uint64_t ready = 0;  // active views set up for this ray (hu, RayView)
    const double ux = u.x(), uy = u.y(), uz = u.z();
    auto setup = [&](int v) {
      if (ready >> v & 1) return;
      ready |= std::uint64_t{1} << v;
      const double* M = &view_rows_[9 * v];
      hu[v][0] = M[0] * ux + M[1] * uy + M[2] * uz;
      hu[v][1] = M[3] * ux + M[4] * uy + M[5] * uz;
      hu[v][2] = M[6] * ux + M[7] * uy + M[8] * uz;
      // The ray in the view, in double; the table bin from the block pass (its direction known
      // to 1e-4 rad, well within the tables' one-bin margins).
      const PolarTable& table = tables_[v];
      const Eigen::Vector3d& hc = table.hc;
      const double qx = hu[v][0] * hc.z() - hc.x() * hu[v][2];
      const double qy = hu[v][1] * hc.z() - hc.y() * hu[v][2];
      RayView& ray = polar[v];
      ray.qn2 = qx * qx + qy * qy;
      ray.a = hc.z() * hc.z();
      ray.b = hc.z() * hu[v][2];
      const int bin = blk.bins[static_cast<std::size_t>(v) * kBlock + j];
      if (bin < 0) {
        ray.rmin2 = 0.0;
        ray.rmax2 = 0.0;
        ray.rect2 = -1.0;
        return;
      }
      ray.rmin2 = table.r2[2 * bin];
      ray.rmax2 = table.r2[2 * bin + 1];
      ray.rect2 = table.r_rect2;
    };
    const std::uint64_t active_views = blk.active[j];
    // Views certified inside below t_hi: inside their image, so the point is seen.
    const bool seen_by_certified = active_views != all_views_;
    double t_cur = blk.t_hi[j];
    double t_out = blk.decider[j] >= 0 ? t_cur : blk.t0[j] * (blk.t0[j] < rays_.t[i] ? 1.0 + 1e-12 : 1.0);
    int b = blk.decider[j] >= 0 && (active_views >> blk.decider[j] & 1) ? blk.decider[j] : hint_view;
    if (!(active_views >> b & 1)) b = active_views ? __builtin_ctzll(active_views) : 0;
    // Probe step where nothing is certified: 2 tolerances, but at least 1 pixel (the bisection
    // below reaches any finer tolerance in log steps instead of linear ones).
    // (Never below 1e-12 of the radius: a step under the spacing of doubles would not move t.)
    const double min_step = std::max(std::max(2.0 * rays_.options.tolerance_px, 1.0) / (1.3 * lane.hints.speed), 1e-12 * rays_.radius);
    auto eval = [&](int v) {
      const Eigen::Vector3d& hc = tables_[v].hc;
      h0[v] = Eigen::Vector3d(hc.x() + t_cur * hu[v][0], hc.y() + t_cur * hu[v][1], hc.z() + t_cur * hu[v][2]);
      result[v] = Project(lane, v, h0[v], &phi[v]);
      return !rays_.hull->CountsAsInside(result[v]);
    };
    auto safe_step = [&](int v) {
      if (result[v] != ViewTest::kOutside) return 0.0;
      const Eigen::Vector3d h1(-hu[v][0], -hu[v][1], -hu[v][2]);
      return HullAccess::Impl::SafeStepFromImageDistance(h0[v], h1, rays_.hull->SafeImageDistance(rays_.hull->views[v], phi[v]));
    };
    if (active_views == 0) {  // every view certifies inside up to t_hi (the support plane)
      if (!(t_cur > 0.0)) return Lose(lane, i);
      return Fix(lane, i, t_cur);
    }
    if (blk.decider[j] == b) {
      // t_hi is where the decider's table stops proving "outside". Where its band (rmin, rmax)
      // is narrow the boundary is right below, where the distance field gives no safe step:
      // the first probe step is taken without testing t_hi itself.
      setup(b);
      const RayView& ray = polar[b];
      const double rmin = std::sqrt(ray.rmin2);
      if (ray.rmax2 <= (rmin + kNarrowBandPx) * (rmin + kNarrowBandPx)) t_cur -= min_step;
    }
    for (;;) {
      setup(b);
      if (polar[b].Outside(t_cur)) {  // certified outside down to OutsideFrom
        t_cur = polar[b].OutsideFrom();
        t_out = t_cur;
      }
      if (!(t_cur > 0.0)) {
        hint_view = b;
        return Lose(lane, i);
      }
      certified_inside[b] = false;
      if (eval(b)) {  // outside b: its safe step, at least min_step
        t_out = t_cur;
        t_cur -= std::max(safe_step(b), min_step);
        continue;
      }
      bool seen = seen_by_certified || result[b] == ViewTest::kInside;
      int rejecter = -1;
      bool table_rejected = false;
      // The other active views in the order b + 1, ..., nv - 1, 0, ..., b - 1.
      const std::uint64_t others = active_views & ~(std::uint64_t{1} << b);
      std::uint64_t high = others & (~std::uint64_t{0} << b);
      std::uint64_t low = others & ((std::uint64_t{1} << b) - 1);
      while (high | low) {
        std::uint64_t& bits = high ? high : low;
        const int v = __builtin_ctzll(bits);
        bits &= bits - 1;
        setup(v);
        certified_inside[v] = polar[v].Inside(t_cur);
        if (certified_inside[v]) {
          seen = true;
          continue;
        }
        if (polar[v].Outside(t_cur)) {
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
      if (!seen && rays_.ignore_unseen) {  // no view sees the point inside its image: outside
        t_out = t_cur;
        t_cur -= min_step;
        continue;
      }
      break;  // inside every silhouette
    }
    hint_view = b;
    // Bracket [t_in, t_out]: views certified inside over the whole bracket (inactive views,
    // polar table, or inside budget from the distance field moving outward) need no further
    // test.
    double t_in = t_cur;
    if (!(t_out > t_in)) return Fix(lane, i, t_in);
    double speed_max = blk.speed2[j] * (1.0 + 1e-5);  // every view at t_hi (squared; float rounding)
    // The speeds at t_hi stand in for those at t_in when the two are a few pixels apart;
    // otherwise (no table certified the outer part, or the walk went far) every view's own.
    std::uint64_t speed_views = active_views;
    if (blk.decider[j] < 0 || (blk.t_hi[j] - t_in) * std::sqrt(speed_max) > 8.0) {
      speed_max = 0.0;
      speed_views = all_views_;
    }
    for (std::uint64_t bits = speed_views & ~active_views; bits != 0; bits &= bits - 1) {
      const int v = __builtin_ctzll(bits);
      setup(v);
      if (tables_[v].hc.z() + t_in * hu[v][2] > 1e-12 * std::abs(tables_[v].hc.z()))
        speed_max = std::max(speed_max, polar[v].Speed2(t_in));
    }
    for (std::uint64_t bits = active_views; bits != 0; bits &= bits - 1) {
      const int v = __builtin_ctzll(bits);
      if (tables_[v].hc.z() + t_in * hu[v][2] > 1e-12 * std::abs(tables_[v].hc.z()))
        speed_max = std::max(speed_max, polar[v].Speed2(t_in));
    }
    speed_max = std::sqrt(speed_max);  // the loops took squares
    if (speed_max > 0.0) lane.hints.speed = speed_max;
    const double width_limit = 2.0 * rays_.options.tolerance_px / (1.02 * std::max(speed_max, 1e-300));
    if (t_out - t_in <= width_limit) return Fix(lane, i, 0.5 * (t_in + t_out));  // (most rays)
    std::uint64_t check = 0;
    bool skipped_inside = seen_by_certified;
    for (std::uint64_t bits = active_views; bits != 0; bits &= bits - 1) {
      const int v = __builtin_ctzll(bits);
      if (certified_inside[v]) {
        if (polar[v].Inside(t_out)) {
          skipped_inside = true;
          continue;
        }
      } else if (result[v] == ViewTest::kInside) {
        const HullView& view = rays_.hull->views[v];
        const double d = rays_.hull->subpixel ? (-phi[v] - view.margin_in) * 0.70710678118654752 * (16.0 / 17.0) * (1.0 - 1e-9)
                                        : -phi[v] - 0.9143 - 1.0 / 16.0;
        const Eigen::Vector3d h1(hu[v][0], hu[v][1], hu[v][2]);
        if (d > 0.0 && HullAccess::Impl::SafeStepFromImageDistance(h0[v], h1, d) >= t_out - t_in) {
          skipped_inside = true;
          continue;
        }
      }
      check |= std::uint64_t{1} << v;
    }
    Bisect(lane, i, t_in, t_out, b, check, skipped_inside, width_limit, views);
  }

  // Bisects [t_in, t_out] (inside / outside) testing the views in `check` until it is at most
  // width_limit long (2 tolerances in every view), then fixes ray i at the midpoint.
  void Bisect(Lane& lane, std::size_t i, double t_in, double t_out, int b, std::uint64_t check, bool skipped_inside,
              double width_limit, RayInViews& views) {
    const auto& hu = views.hu;
    const auto& polar = views.polar;
    auto& h0 = views.h0;
    auto& phi = views.phi;
    auto& result = views.result;
    const int nv = rays_.num_views;
    while (t_out - t_in > width_limit) {
      const double t_cur = 0.5 * (t_in + t_out);
      if (!(t_cur > t_in && t_cur < t_out)) break;  // the bracket is down to adjacent doubles
      bool inside = true;
      bool seen = skipped_inside;
      for (int k = 0; k < nv && inside; ++k) {
        const int v = b + k < nv ? b + k : b + k - nv;
        if (!(check >> v & 1)) continue;
        if (polar[v].Inside(t_cur)) {
          seen = true;
          continue;
        }
        bool outside = polar[v].Outside(t_cur);
        if (!outside) {
          const Eigen::Vector3d& hc = tables_[v].hc;
          h0[v] = Eigen::Vector3d(hc.x() + t_cur * hu[v][0], hc.y() + t_cur * hu[v][1], hc.z() + t_cur * hu[v][2]);
          result[v] = Project(lane, v, h0[v], &phi[v]);
          outside = !rays_.hull->CountsAsInside(result[v]);
        }
        if (outside) {
          inside = false;
          b = v;
          break;
        }
        seen = seen || result[v] == ViewTest::kInside;
      }
      if (inside && (seen || !rays_.ignore_unseen)) t_in = t_cur;
      else t_out = t_cur;
    }
    Fix(lane, i, 0.5 * (t_in + t_out));
  }

  CompressionRays& rays_;
  std::vector<PolarTable> tables_;  // per view (also holds M_v c + m_v)
  std::vector<double> view_rows_;   // per view M_v row-major (9 doubles)
  // Per lane, from its previous ray: the view that rejected it last (tested first) and the
  // largest image speed (px / m) at its crossing (sets the minimum step).
  struct Hints {
    int view = 0;
    double speed = 0;
  };
  static constexpr std::size_t kLane = 512;  // rays per lane (4 blocks)
  std::vector<Hints> lane_hints_;
  // What a lane adds to the summary and the rays' counters (merged after the parallel loop).
  struct LaneCounts {
    std::uint64_t projections = 0, table_lookups = 0;
    std::size_t fixed = 0, lost = 0;
  };
  std::size_t next_ray_ = 0;        // rays [0, next_ray_) are solved
  // Ray blocks: every view's polar-table bounds for kBlock rays at once, in plain
  // loops over the rays that the compiler vectorises (structure of arrays).
  static constexpr int kBlock = 128;
  struct ViewCoefficients {  // q = A u (image direction of ray u), b = B . u, a = hc.z^2
    float ax[3], ay[3], bz[3];
    float a = 0, inv_a = 0;
    // Bounds of the float rounding of q (each component) and of b for a unit u, and the
    // smallest |q| whose image direction is known to 1e-4 rad (smaller: not certified).
    float q_error = 0, b_error = 0, q_min = 0;
    bool valid = false;
  };
  std::vector<ViewCoefficients> coefficients_;
  std::uint64_t all_views_ = 0;  // bit v set for every view
  // The block pass works in float (8 lanes with AVX2): every certificate is moved toward "not
  // certified" by more than the rounding (bounded per view), SolveRay redoes its own tests in
  // double.
  struct RayBlock {
    float ux[kBlock], uy[kBlock], uz[kBlock];
    double t0[kBlock];             // start (the sphere, or where the ray comes up through the plane)
    float t0f[kBlock];             // t0 rounded down
    double t_hi[kBlock];           // (t_hi, t0] is certified outside (by one view's table)
    int decider[kBlock];           // that view (-1: none, t_hi = t0)
    std::uint64_t active[kBlock];  // views not certified inside over (0, t_hi]
    float speed2[kBlock];          // max over views of the squared image speed at t_hi
    float s_best[kBlock];          // 1 / t_hi while the views are scanned
    float s_lo[kBlock], t_hif[kBlock];  // 1 / t_hi (rounded down), t_hi
    // per view (view-major): certified inside for 1 / t > sigma_in (NaN: never); |q|; b
    std::vector<float> sigma_in, qn, b;
    std::vector<int> bins;  // per view (view-major): polar-table bin (-1: no table)
    PolarTable::InverseRadii inv_r[kBlock];
  };
  // A lane's work space (a thread's block, the lane's hints and counts).
  struct Lane {
    RayBlock& block;
    Hints& hints;
    LaneCounts& counts;
  };
  // CompressionRays::Project, Fix and Lose with the counts kept in the lane.
  ViewTest Project(Lane& lane, int v, const Eigen::Vector3d& h, double* phi) const {
    ++lane.counts.projections;
    return rays_.hull->Classify(rays_.hull->views[v], h, phi);
  }
  void Fix(Lane& lane, std::size_t i, double ti) const {
    rays_.SetFixed(i, ti);
    ++lane.counts.fixed;
  }
  void Lose(Lane& lane, std::size_t i) const {
    rays_.SetLost(i);
    ++lane.counts.lost;
  }
};

FastCompression::FastCompression(CompressionRays& rays) : rays_(rays) {
  const HullAccess::Impl& hull = *rays.hull;
  const int num_views = rays.num_views;
  tables_.resize(num_views);
  for (const HullView& view : hull.views)
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) view_rows_.push_back(view.M(r, c));
  // The views' tables are independent (each from its own outline): built in parallel.
  tbb::parallel_for(0, num_views, [&](int v) { BuildPolarTable(hull.views[v], hull.subpixel, rays.center, &tables_[v]); });
  all_views_ = num_views == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << num_views) - 1;
  coefficients_.resize(num_views);
  for (int v = 0; v < num_views; ++v) {
    const Eigen::Matrix3d& M = hull.views[v].M;
    const Eigen::Vector3d& hc = tables_[v].hc;
    ViewCoefficients& c = coefficients_[v];
    double ax1 = 0, ay1 = 0, bz1 = 0;  // 1-norms
    for (int k = 0; k < 3; ++k) {
      const double ax = hc.z() * M(0, k) - hc.x() * M(2, k);
      const double ay = hc.z() * M(1, k) - hc.y() * M(2, k);
      const double bz = hc.z() * M(2, k);
      c.ax[k] = static_cast<float>(ax);
      c.ay[k] = static_cast<float>(ay);
      c.bz[k] = static_cast<float>(bz);
      ax1 += std::abs(ax);
      ay1 += std::abs(ay);
      bz1 += std::abs(bz);
    }
    c.a = static_cast<float>(hc.z() * hc.z());
    c.inv_a = static_cast<float>(1.0 / (hc.z() * hc.z()));
    // Rounding of a float dot product with a unit vector given in float: the coefficients and
    // u (2^-24 each) and three products and two sums, generously 8 * 2^-24 of the 1-norm; the
    // norm of q (two components, a square root) adds less than doubling it.
    constexpr double kUnit = 8.0 / 16777216.0;
    c.q_error = static_cast<float>(2.0 * kUnit * (ax1 + ay1));
    c.b_error = static_cast<float>(kUnit * bz1);
    // Direction error ~ q_error / |q|: below 1e-4 rad.
    c.q_min = static_cast<float>(1e4 * c.q_error);
    c.valid = tables_[v].valid;
  }
  // First ray's minimum step: the largest image speed at the sphere's nearest approach to a camera.
  double speed = 0.0;
  for (const HullView& view : hull.views) {
    const double depth = view.camera.Depth(rays.center) - rays.radius;
    const double f = std::max(view.camera.intrinsics.fx, view.camera.intrinsics.fy);
    speed = std::max(speed, depth > 1e-9 ? f / depth : f / (1e-3 * rays.radius));
  }
  lane_hints_.assign((rays.states.size() + kLane - 1) / kLane, Hints{0, speed > 0 ? speed : 1.0 / rays.radius});
}

}  // namespace

std::unique_ptr<CompressionAlgorithm> MakeFastCompression(CompressionRays& rays) {
  return std::make_unique<FastCompression>(rays);
}

}  // namespace fvg
