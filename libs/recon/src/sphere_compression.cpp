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
  if (!(tolerance_px > 0.0 && tolerance_px < 1e6)) return fail("tolerance_px must be positive");
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  return true;
}

// Longest probe along a grazing ray, in fine steps (features thinner than this along such a
// ray can be stepped over; the paper's coarse steps have the same property at t / steps).
constexpr double kMaxProbe = 2.0;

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
  std::vector<double> t_out;    // fast: last position known outside (bracket's outer end)
  std::vector<double> t_in;     // fast: bracket's inner end (known inside)
  std::vector<double> speed;    // pixels per metre along the ray at the last full scan (0: unknown)
  std::vector<double> last_step;
  std::vector<double> fine;     // paper: fine step after the first entry
  std::vector<int> block;       // view that last showed the point outside (tested first)
  std::vector<std::uint8_t> scanned;       // fast: all views scanned since the last long step
  std::vector<std::uint8_t> short_steps;   // fast: short steps since the last scan
  std::vector<std::uint64_t> check_views;  // fast: views to re-check for hull membership
  std::vector<double> inside_floor;        // fast: other views stay inside for t >= this
  double speed_estimate = 0;  // pixels per metre at the centre (before a point's first scan)
  std::vector<float> image_dirs;              // fast: M_v u per point and view (3 floats)
  std::vector<Eigen::Vector3d> center_images;  // M_v c + m_v per view
  bool ignore_unseen = false;  // kIgnoreView: a point no view sees inside its image is outside
  bool eval_seen = false;      // set by EvalView when a view sees the point inside

  double paper_min_step = 0;  // floor of the paper's coarse step (lost points must reach c)
  int iteration = 0;
  std::size_t active = 0;
  SphereCompressionSummary summary;

  Eigen::Vector3d PointAt(std::size_t i, double ti) const { return center + ti * topology->directions[i]; }

  // Inside every silhouette? Tests the point's blocking view first and remembers the rejecter.
  bool Inside(std::size_t i, const Eigen::Vector3d& p) {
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

  // Fast mode, one move of point i (see the header and docs/reconstruction.md).
  //  - The blocking view (last seen outside) is tested first; a long safe step in it is taken
  //    without looking at the other views.
  //  - When its safe step becomes short (near that silhouette), all views are scanned once: the
  //    longest safe step wins, and every view found inside gets an "inside budget" (how far the
  //    point may go on and provably stay inside it). Later hull-membership checks need only
  //    the views without a budget.
  //  - Steps are at least the fine length (2 * tolerance in pixel-equivalents); the step that
  //    enters brackets the crossing, bisected until it projects to <= 2 * tolerance.
  double MinStep(std::size_t i) const {
    const double s = speed[i] > 0 ? speed[i] : speed_estimate;
    return 2.0 * options.tolerance_px / (1.3 * s);  // margin for the speed changing along the ray
  }

  void Advance(std::size_t i, double step) {
    t_out[i] = t[i];
    last_step[i] = step;
    const double next = t[i] - step;
    if (next <= 0.0) return Lose(i);
    t[i] = next;
    positions[i] = PointAt(i, next);
  }

  // Evaluates view v at the point; returns true when it counts as outside, with *step the safe
  // step (0 when unknown) and *inside_budget the safe distance to stay inside (0 when none).
  bool EvalView(std::size_t i, int v, double ti, double* step, double* inside_budget, double* view_speed) {
    const HullView& view = hull->views[v];
    // h(t) = M (c + t u) + m = hc + t * hu, with hu = M u cached per point and view.
    const float* hu = &image_dirs[(i * num_views + v) * 3];
    const Eigen::Vector3d& hc = center_images[v];
    const Eigen::Vector3d h0(hc.x() + ti * hu[0], hc.y() + ti * hu[1], hc.z() + ti * hu[2]);
    double phi = 0.0;
    ++summary.projections_tested;
    const ViewTest r = hull->Classify(view, h0, &phi);
    *step = 0.0;
    if (inside_budget) *inside_budget = 0.0;
    if (r == ViewTest::kBehind) return !hull->CountsAsInside(r);
    if (r == ViewTest::kInside) eval_seen = true;
    if (r != ViewTest::kOutside && !inside_budget && !view_speed) return !hull->CountsAsInside(r);
    const Eigen::Vector3d h1(-hu[0], -hu[1], -hu[2]);  // moving toward the centre
    if (view_speed) *view_speed = HullAccess::Impl::ImageSpeed(h0, h1);
    if (r == ViewTest::kOutsideImage) return !hull->CountsAsInside(r);
    if (r == ViewTest::kOutside) {
      *step = HullAccess::Impl::SafeStepFromImageDistance(h0, h1, hull->SafeImageDistance(view, phi));
      return true;
    }
    if (inside_budget) {
      const double d = hull->subpixel ? (-phi - view.margin_in) * 0.70710678118654752 * (16.0 / 17.0) * (1.0 - 1e-9) : -phi - 0.9143 - 1.0 / 16.0;
      *inside_budget = d > 0 ? HullAccess::Impl::SafeStepFromImageDistance(h0, h1, d) : 0.0;
    }
    return false;
  }

  // Scans every view at t[i]: returns whether any is outside, the longest safe step and its
  // view (in block[i]); records the views to re-check and the inside floor.
  bool FullScan(std::size_t i, const Eigen::Vector3d& p, const Eigen::Vector3d& toward, double* best_step) {
    bool outside = false;
    double best = 0.0;
    double max_speed = 0.0;
    double min_budget = std::numeric_limits<double>::infinity();
    std::uint64_t check = 0;
    const double horizon = 4.0 * MinStep(i);
    eval_seen = false;
    const bool need_speed = !(speed[i] > 0);
    for (int v = 0; v < num_views; ++v) {
      double step = 0, budget = 0, view_speed = 0;
      const bool out = EvalView(i, v, t[i], &step, &budget, need_speed ? &view_speed : nullptr);
      max_speed = std::max(max_speed, view_speed);
      if (out) {
        if (!outside || step > best) {
          best = step;
          block[i] = v;
        }
        outside = true;
        check |= std::uint64_t{1} << v;
      } else if (budget < horizon) {
        check |= std::uint64_t{1} << v;  // too close to its outline: re-check every time
      } else {
        min_budget = std::min(min_budget, budget);
      }
    }
    if (!outside && !eval_seen && ignore_unseen) outside = true;  // seen by no view: no evidence
    if (need_speed) speed[i] = max_speed;
    scanned[i] = 1;
    check_views[i] = check;
    inside_floor[i] = t[i] - min_budget;
    *best_step = best;
    return outside;
  }

  // Largest image speed over the views in front, at the point's current position.
  double SpeedAt(std::size_t i) const {
    const Eigen::Vector3d p = PointAt(i, t[i]);
    const Eigen::Vector3d toward = -topology->directions[i];
    double best = 0.0;
    for (const HullView& view : hull->views) {
      const Eigen::Vector3d h0 = view.M * p + view.m;
      if (h0.z() > 1e-12) best = std::max(best, HullAccess::Impl::ImageSpeed(h0, view.M * toward));
    }
    return best;
  }

  void Enter(std::size_t i) {
    speed[i] = SpeedAt(i);
    t_in[i] = t[i];
    if (!(t_out[i] > t_in[i])) return Fix(i, t[i]);  // started inside (unverified sphere)
    if ((t_out[i] - t_in[i]) * speed[i] * 1.02 <= 2.0 * options.tolerance_px) return Fix(i, 0.5 * (t_in[i] + t_out[i]));
    states[i] = PointState::kEntered;
    t[i] = 0.5 * (t_in[i] + t_out[i]);
    positions[i] = PointAt(i, t[i]);
  }

  // Hull membership at distance ti, testing only the views without an inside budget there.
  bool InsideWithBudget(std::size_t i, double ti) {
    if (!(ti >= inside_floor[i])) return Inside(i, PointAt(i, ti));
    const std::uint64_t all = num_views == 64 ? ~std::uint64_t{0} : ((std::uint64_t{1} << num_views) - 1);
    eval_seen = (check_views[i] & all) != all;
    for (int v = 0; v < num_views; ++v) {
      if (!(check_views[i] >> v & 1)) continue;
      double step = 0.0;
      if (EvalView(i, v, ti, &step, nullptr, nullptr)) {
        block[i] = v;
        return false;
      }
    }
    return eval_seen || !ignore_unseen;
  }

  void FastMove(std::size_t i) {
    const Eigen::Vector3d toward = -topology->directions[i];
    if (states[i] == PointState::kEntered) {  // bisection of the bracket [t_in, t_out]
      const double mid = 0.5 * (t_in[i] + t_out[i]);
      if (InsideWithBudget(i, mid)) t_in[i] = mid;
      else t_out[i] = mid;
      if ((t_out[i] - t_in[i]) * speed[i] * 1.02 <= 2.0 * options.tolerance_px)
        return Fix(i, 0.5 * (t_in[i] + t_out[i]));
      t[i] = 0.5 * (t_in[i] + t_out[i]);
      positions[i] = PointAt(i, t[i]);
      return;
    }
    const Eigen::Vector3d p = PointAt(i, t[i]);
    const int b = block[i];
    double step_b = 0.0;
    eval_seen = false;
    const bool out_b = EvalView(i, b, t[i], &step_b, nullptr, nullptr);
    const bool seen_b = eval_seen;
    const double min_step = MinStep(i);
    if (out_b) {
      if (step_b >= 4.0 * min_step) {
        scanned[i] = 0;  // rescan when it gets short again: the best view may have changed
        short_steps[i] = 0;
        return Advance(i, step_b);
      }
      // Short step in the blocking view: scan all views once for a longer one (and again every
      // 8 short steps: a ray grazing one outline crawls there while another view may allow a
      // long step). Grazing rays would crawl at the fine step: after 3 short steps the probe
      // length doubles, up to kMaxProbe fine steps; a probe that enters is bisected back.
      const int shorts = ++short_steps[i];
      const double probe = min_step * std::min(kMaxProbe, std::ldexp(1.0, std::max(0, shorts - 3)));
      if (!scanned[i] || shorts % 8 == 0) {
        double best = 0.0;
        FullScan(i, p, toward, &best);
        return Advance(i, std::max(best, probe));
      }
      return Advance(i, std::max(step_b, probe));
    }
    // Inside the blocking view: is the point inside the hull?
    if (t[i] >= inside_floor[i]) {
      const std::uint64_t check = check_views[i] & ~(std::uint64_t{1} << b);
      const std::uint64_t all = num_views == 64 ? ~std::uint64_t{0} : ((std::uint64_t{1} << num_views) - 1);
      // Views with an inside budget saw the point inside their image.
      eval_seen = seen_b || (check_views[i] & all) != all;
      double best = 0.0;
      bool outside = false;
      for (int v = 0; v < num_views; ++v) {
        if (!(check >> v & 1)) continue;
        double step = 0.0;
        if (EvalView(i, v, t[i], &step, nullptr, nullptr)) {
          if (!outside || step > best) {
            best = step;
            block[i] = v;
          }
          outside = true;
        }
      }
      if (!outside && (eval_seen || !ignore_unseen)) return Enter(i);
      return Advance(i, std::max(best, min_step));
    }
    double best = 0.0;
    if (!FullScan(i, p, toward, &best)) return Enter(i);
    Advance(i, std::max(best, MinStep(i)));
  }
};

SphereCompression::SphereCompression(std::shared_ptr<const VisualHullTest> hull, const Eigen::Vector3d& center,
                                     double radius, const SphereCompressionOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Stopwatch watch;
  std::string why;
  Require(options.Check(&why), "sphere compression options: " + why);
  Require(hull != nullptr, "sphere compression: no visual hull test");
  Require(center.allFinite(), "sphere compression: centre is not finite");
  Require(radius > 0.0 && std::isfinite(radius), "sphere compression: radius must be positive and finite");
  Require(hull->NumViews() <= 64, "sphere compression: at most 64 views are supported");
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
  m.t_out.assign(count, radius);
  m.t_in.assign(count, 0.0);
  m.speed.assign(count, 0.0);
  m.last_step.assign(count, 0.0);
  m.fine.assign(count, 0.0);
  m.block.assign(count, 0);
  m.scanned.assign(count, 0);
  m.short_steps.assign(count, 0);
  m.check_views.assign(count, ~std::uint64_t{0});
  m.inside_floor.assign(count, std::numeric_limits<double>::infinity());
  m.active = count;
  // Floor of the paper's coarse step: the tolerance at the centre's scale (largest f / depth).
  double pixels_per_metre = 0.0;
  for (const HullView& view : m.hull->views) {
    const double depth = view.camera.Depth(center);
    if (depth > 0) pixels_per_metre = std::max(pixels_per_metre, std::max(view.camera.intrinsics.fx, view.camera.intrinsics.fy) / depth);
  }
  m.ignore_unseen = m.hull->options.outside_image == OutsideImagePolicy::kIgnoreView;
  if (options.mode == CompressionMode::kFast) {
    for (const HullView& view : m.hull->views) m.center_images.push_back(view.M * center + view.m);
    m.image_dirs.resize(count * m.num_views * 3);
    for (std::size_t i = 0; i < count; ++i)
      for (int v = 0; v < m.num_views; ++v) {
        const Eigen::Vector3d hu = m.hull->views[v].M * m.topology->directions[i];
        float* out = &m.image_dirs[(i * m.num_views + v) * 3];
        out[0] = static_cast<float>(hu.x());
        out[1] = static_cast<float>(hu.y());
        out[2] = static_cast<float>(hu.z());
      }
  }
  m.speed_estimate = pixels_per_metre > 0 ? pixels_per_metre : 1.0 / radius;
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
      for (std::size_t i = 0; i < count; ++i) {
        // First move: start from the view that blocked the previous point (grid neighbours
        // are usually blocked by the same view).
        if (m.iteration == 0 && i > 0) m.block[i] = m.block[i - 1];
        if (m.states[i] == PointState::kMoving || m.states[i] == PointState::kEntered) m.FastMove(i);
      }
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
