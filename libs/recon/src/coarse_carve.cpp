#include "coarse_carve.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "fvg/core/error.h"
#include "hull_internal.h"
#include "polar_table.h"

namespace fvg::recon_detail {

VoxelBox MakeVoxelBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int resolution) {
  VoxelBox box;
  const Eigen::Vector3d extent = (hi - lo).cwiseMax(Eigen::Vector3d::Constant(1e-9));
  box.step = extent.maxCoeff() / std::max(1, resolution);
  box.nx = std::max(1, static_cast<int>(std::ceil(extent.x() / box.step - 1e-9)));
  box.ny = std::max(1, static_cast<int>(std::ceil(extent.y() / box.step - 1e-9)));
  box.nz = std::max(1, static_cast<int>(std::ceil(extent.z() / box.step - 1e-9)));
  // Centred on the box: voxel centres at lo + (i + 0.5) step, shifted so the grid is symmetric.
  const Eigen::Vector3d covered = box.step * Eigen::Vector3d(box.nx, box.ny, box.nz);
  box.origin = 0.5 * (lo + hi) - 0.5 * covered + Eigen::Vector3d::Constant(0.5 * box.step);
  return box;
}

namespace {

using Impl = HullAccess::Impl;

double FocalOf(const HullView& v) { return 0.5 * (v.camera.intrinsics.fx + v.camera.intrinsics.fy); }

// Inside depth at x and, with `footprint_m` > 0, the views that exclude the ball of that radius.
struct PointEvaluation {
  double depth = 0.0;
  int excluded_by = 0;
  int first_excluder = -1;
  int seen_by = 0;
};

// stop_outside: return as soon as the depth is <= stop_at (0 unless given; then it is some
// value <= stop_at, not the largest violation; points deeper than stop_at get the same depth
// either way, the minimum being the same). With stop_outside, `carver` (when given) names a view
// tried first and is set to the view that stopped the evaluation: neighbouring points are mostly
// carved by the same view, and whether a point is deeper than stop_at and its depth (a minimum)
// do not depend on the order of the views.
PointEvaluation Evaluate(const Impl& impl, const Eigen::Vector3d& x, double footprint_m, bool stop_outside = false,
                         int* carver = nullptr, double stop_at = 0.0) {
  PointEvaluation e;
  const bool ignore = impl.options.outside_image == OutsideImagePolicy::kIgnoreView;
  const bool outside_carves = impl.options.outside_image == OutsideImagePolicy::kOutside;
  double depth = std::numeric_limits<double>::infinity();
  if (stop_outside) {  // the bounds first: no projection for what they carve
    if (impl.has_plane) depth = std::min(depth, impl.plane_normal.dot(x) + impl.plane_offset);
    if (impl.has_ball) depth = std::min(depth, impl.ball_radius - (x - impl.ball_center).norm());
    if (depth <= stop_at) {
      e.depth = depth;
      return e;
    }
  }
  const std::size_t n_views = impl.views.size();
  const std::size_t first = stop_outside && carver ? static_cast<std::size_t>(*carver) % n_views : 0;
  for (std::size_t j = 0; j < n_views; ++j) {
    // Views first, first + 1, ..., wrapping around (0, 1, ... without a carver).
    const std::size_t k = first + j < n_views ? first + j : first + j - n_views;
    const HullView& v = impl.views[k];
    const Eigen::Vector3d h = v.M * x + v.m;
    double phi = 0.0;
    const ViewTest t = impl.Classify(v, h, &phi);
    bool excludes = false;
    if (t == ViewTest::kBehind) {
      if (!ignore) {
        depth = -std::numeric_limits<double>::infinity();
        excludes = true;
      }
    } else if (t == ViewTest::kOutsideImage) {
      if (outside_carves) {
        depth = std::min(depth, -1e-3);
        excludes = true;
      }
    } else {
      ++e.seen_by;
      const double metres_per_px = h.z() / FocalOf(v);
      depth = std::min(depth, -phi * metres_per_px);
      // phi is the staircase distance; the classified outline lies within ~margin of it.
      const double margin = impl.subpixel ? v.margin_out : 1.0;
      if (footprint_m > 0 && phi > footprint_m / metres_per_px + margin) excludes = true;
    }
    if (excludes) {
      if (e.excluded_by == 0) e.first_excluder = static_cast<int>(k);
      ++e.excluded_by;
    }
    if (stop_outside && depth <= stop_at) {
      if (carver) *carver = static_cast<int>(k);
      e.depth = depth;
      return e;
    }
  }
  if (impl.has_plane) depth = std::min(depth, impl.plane_normal.dot(x) + impl.plane_offset);
  if (impl.has_ball) depth = std::min(depth, impl.ball_radius - (x - impl.ball_center).norm());
  if (ignore && e.seen_by == 0) depth = -std::numeric_limits<double>::infinity();
  e.depth = depth;
  return e;
}

}  // namespace

double InsideDepth(const VisualHullTest& hull, const Eigen::Vector3d& point) {
  return Evaluate(HullAccess::Get(hull), point, 0.0).depth;
}

double InsideDepthAbove(const VisualHullTest& hull, const Eigen::Vector3d& point, double threshold, int* first_view) {
  if (!(threshold > -std::numeric_limits<double>::infinity())) return InsideDepth(hull, point);
  return Evaluate(HullAccess::Get(hull), point, 0.0, true, first_view, threshold).depth;
}

CoarseCarve CarveCoarse(const VisualHullTest& hull, const VoxelBox& box, bool with_exclusions, bool inside_only) {
  const Impl& impl = HullAccess::Get(hull);
  CoarseCarve carve;
  carve.box = box;
  const std::size_t n = box.size();
  carve.depth_m.assign(n, 0.0f);
  if (with_exclusions) {
    carve.excluded_by.assign(n, 0);
    carve.first_excluder.assign(n, 0);
    carve.seen_by.assign(n, 0);
  }
  const double footprint = with_exclusions ? 0.5 * std::sqrt(3.0) * box.step : 0.0;
  const bool stop_outside = inside_only && !with_exclusions;
  tbb::parallel_for(tbb::blocked_range<int>(0, box.nz), [&](const tbb::blocked_range<int>& zs) {
    int carver = 0;  // the view that carved the last outside voxel (Evaluate)
    for (int z = zs.begin(); z < zs.end(); ++z)
      for (int y = 0; y < box.ny; ++y)
        for (int x = 0; x < box.nx; ++x) {
          const std::size_t i = box.Index(x, y, z);
          const PointEvaluation e =
              Evaluate(impl, box.Center(x, y, z), footprint, stop_outside, stop_outside ? &carver : nullptr);
          const double d = std::clamp(e.depth, -1e30, 1e30);
          carve.depth_m[i] = static_cast<float>(d);
          if (with_exclusions) {
            carve.excluded_by[i] = static_cast<std::uint8_t>(std::min(e.excluded_by, 255));
            carve.first_excluder[i] = static_cast<std::uint16_t>(std::max(e.first_excluder, 0));
            carve.seen_by[i] = static_cast<std::uint8_t>(std::min(e.seen_by, 255));
          }
        }
  });
  return carve;
}

Eigen::Vector3d ClimbInsideDepth(const VisualHullTest& hull, const Eigen::Vector3d& start, double initial_step,
                                 double min_step, double max_travel, double* depth) {
  Eigen::Vector3d best = start;
  double best_depth = InsideDepth(hull, start);
  int first_view = 0;  // the view that last showed a point no deeper than the best: tried first
  std::vector<Eigen::Vector3d> directions;
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz)
        if (dx || dy || dz) directions.push_back(Eigen::Vector3d(dx, dy, dz).normalized());
  for (double step = initial_step; step >= min_step;) {
    Eigen::Vector3d candidate = best;
    double candidate_depth = best_depth;
    for (const Eigen::Vector3d& d : directions) {
      const Eigen::Vector3d x = best + step * d;
      if ((x - start).norm() > max_travel) continue;
      // Only a deeper point moves the climb: its depth is exact, the others' only below.
      const double v = InsideDepthAbove(hull, x, candidate_depth, &first_view);
      if (v > candidate_depth) {
        candidate_depth = v;
        candidate = x;
      }
    }
    if (candidate_depth > best_depth) {
      best = candidate;
      best_depth = candidate_depth;
    } else {
      step *= 0.5;
    }
  }
  if (depth) *depth = best_depth;
  return best;
}

namespace {

// Inside the support plane and the bounding ball by more than the rounding of a march's points
// (which lie on the segment only to within a few ulps of their coordinates).
bool WithinBoundsWithMargin(const Impl& impl, const Eigen::Vector3d& x) {
  constexpr double kMargin = 1e-9;  // m
  if (impl.has_plane && !(impl.plane_normal.dot(x) + impl.plane_offset > kMargin)) return false;
  if (impl.has_ball && !(impl.ball_radius - (x - impl.ball_center).norm() > kMargin)) return false;
  return true;
}

// Whether the view certifies the segment from the point with homogeneous image h (h.z > 0) to
// the certificate's target (StarCertificate).
inline bool Certifies(const StarCertificate::View& view, const Eigen::Vector3d& h) {
  if (!view.valid) return false;
  const double inv = 1.0 / h.z();
  const double dx = h.x() * inv - view.cx;
  const double dy = h.y() * inv - view.cy;
  const double d2 = dx * dx + dy * dy;
  return d2 < view.disc2 || d2 < view.bin_r2[PolarBin(dx, dy)];
}

}  // namespace

std::size_t StarCertificate::ValidViews() const {
  std::size_t count = 0;
  for (const View& v : views) count += v.valid;
  return count;
}

StarCertificate MakeStarCertificate(const VisualHullTest& hull, const Eigen::Vector3d& target,
                                    const std::vector<PolarTable>* tables) {
  const Impl& impl = HullAccess::Get(hull);
  StarCertificate certificate;
  certificate.target = target;
  certificate.within_bounds = WithinBoundsWithMargin(impl, target);
  const std::size_t nv = impl.views.size();
  certificate.views.resize(nv);
  if (tables)
    Require(tables->size() == nv, "star certificate: " + std::to_string(tables->size()) + " polar tables for " +
                                      std::to_string(nv) + " views");
  tbb::parallel_for(std::size_t{0}, nv, [&](std::size_t k) {
    PolarTable built;
    if (!tables) BuildPolarTable(impl.views[k], impl.subpixel, target, &built);
    const PolarTable& table = tables ? (*tables)[k] : built;
    if (!table.valid) return;
    // rmin of every bin (rmin is 0 everywhere when the target's image is not certainly inside).
    double smallest = std::numeric_limits<double>::infinity(), largest = 0.0;
    for (int b = 0; b < kPolarBins; ++b) {
      smallest = std::min(smallest, static_cast<double>(table.r[2 * b]));
      largest = std::max(largest, static_cast<double>(table.r[2 * b]));
    }
    if (!(largest > 0.0)) return;
    StarCertificate::View& view = certificate.views[k];
    view.valid = true;
    view.cx = table.cx;
    view.cy = table.cy;
    // A direction computed from a march's point is off the exact one by about 1e-12 px / its
    // distance from the target's image: beyond 1e-7 px that moves it by at most one bin, so
    // each bin takes the smallest rmin of itself and its two neighbours. Within 1e-7 px every
    // direction is certified: rmin > 0 needs the target's image 1e-3 disk radii (>= 0.17 px)
    // away from every disk that covers the boundary, so the class there is the target's own.
    const double disc = std::max(smallest, 1e-7);
    view.disc2 = disc * disc * (1.0 - 1e-6);
    view.bin_r2.resize(kPolarBins);
    for (int b = 0; b < kPolarBins; ++b) {
      const double r = std::min({table.r[2 * ((b + kPolarBins - 1) % kPolarBins)], table.r[2 * b],
                                 table.r[2 * ((b + 1) % kPolarBins)]});
      view.bin_r2[b] = static_cast<float>(r * r * (1.0 - 1e-6));
    }
  });
  certificate.every_view_valid = certificate.ValidViews() == certificate.views.size();
  return certificate;
}

bool SegmentCertified(const VisualHullTest& hull, const StarCertificate& certificate, const Eigen::Vector3d& from) {
  const Impl& impl = HullAccess::Get(hull);
  if (!certificate.within_bounds || certificate.views.size() != impl.views.size() ||
      !WithinBoundsWithMargin(impl, from))
    return false;
  for (std::size_t k = 0; k < impl.views.size(); ++k) {
    const Eigen::Vector3d h = impl.views[k].M * from + impl.views[k].m;
    if (!(h.z() > 1e-12) || !Certifies(certificate.views[k], h)) return false;
  }
  return true;
}

double InsideRun(const VisualHullTest& hull, const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                 double probe_px, std::uint64_t* projections, const StarCertificate* certificate,
                 bool from_is_inside) {
  constexpr double kAll = std::numeric_limits<double>::infinity();
  const Impl& impl = HullAccess::Get(hull);
  const Eigen::Vector3d delta = to - from;
  const double length = delta.norm();
  if (!(length > 0)) return hull.Contains(from, projections) ? kAll : 0.0;
  const Eigen::Vector3d dir = delta / length;
  const std::size_t nv = impl.views.size();
  std::uint64_t reads = 0;
  double s = 0.0;
  bool inside = from_is_inside || hull.Contains(from, &reads);
  // Views that certify the rest of the segment (once certified, a view certifies every later
  // point: the rest of the segment is part of what it certified).
  const bool use_certificate = certificate && certificate->within_bounds && certificate->target == to &&
                               certificate->views.size() == nv && certificate->every_view_valid;
  // Per view: the image direction of the segment (M dir, the same at every step), and the
  // march point's image and class, kept from the probe test that found it inside (the next
  // step is taken from that same point).
  struct ViewState {
    Eigen::Vector3d h1, h0;
    ViewTest test = ViewTest::kBehind;
    double phi = 0.0;
    bool certified = false;
  };
  thread_local std::vector<ViewState> state;
  state.resize(nv);
  for (std::size_t k = 0; k < nv; ++k) {
    state[k].h1 = impl.views[k].M * dir;
    state[k].certified = false;
  }
  bool classified = false;  // state[].h0 / test / phi hold the current point's (the probe's)
  std::size_t uncertified = nv;
  // A march that never ends (probe steps shrinking to nothing far from every camera) is cut off:
  // at most this many steps, then the rest is taken as inside (nothing disproved it).
  for (int steps = 0; inside && s < length && steps < 100000; ++steps) {
    const Eigen::Vector3d x = from + s * dir;
    reads += nv;
    for (std::size_t k = 0; k < nv; ++k) {
      ViewState& view = state[k];
      if (!classified) view.h0 = impl.views[k].M * x + impl.views[k].m;
      if (use_certificate && !view.certified && view.h0.z() > 1e-12 && Certifies(certificate->views[k], view.h0)) {
        view.certified = true;
        --uncertified;
      }
    }
    // Every probe still to come lies on the certified rest of the segment: all inside.
    if (use_certificate && uncertified == 0 && WithinBoundsWithMargin(impl, x)) break;
    double safe = std::numeric_limits<double>::infinity();
    double speed = 0.0;
    for (std::size_t k = 0; k < nv; ++k) {
      const HullView& v = impl.views[k];
      ViewState& view = state[k];
      const Eigen::Vector3d& h0 = view.h0;
      const Eigen::Vector3d& h1 = view.h1;
      if (!(h0.z() > 1e-12)) {
        safe = 0.0;
        continue;
      }
      const double q_norm = Impl::ImageOffsetNorm(h0, h1);  // shared by the speed and the safe step
      speed = std::max(speed, Impl::ImageSpeedFromOffset(h0, q_norm));
      if (!classified) view.test = impl.Classify(v, h0, &view.phi);
      const ViewTest t = view.test;
      const double phi = view.phi;
      double image_distance = 0.0;
      if (t == ViewTest::kInside) {
        image_distance = impl.SafeInsideImageDistance(v, phi);
      } else if (t == ViewTest::kOutsideImage && impl.options.outside_image != OutsideImagePolicy::kOutside) {
        // Outside the image the view does not veto: safe until the projection reaches the image.
        const double u = h0.x() / h0.z(), w = h0.y() / h0.z();
        const double dx = std::max({-0.5 - u, u - (v.width - 0.5), 0.0});
        const double dy = std::max({-0.5 - w, w - (v.height - 0.5), 0.0});
        image_distance = std::max(dx, dy) - 1e-6;
      }
      safe = std::min(safe, Impl::SafeStepFromImageDistance(h0, h1, image_distance, q_norm));
    }
    classified = false;
    if (impl.has_plane) {
      const double height = impl.plane_normal.dot(x) + impl.plane_offset;
      const double fall = -impl.plane_normal.dot(dir);
      if (fall > 0) safe = std::min(safe, height / fall * (1.0 - 1e-12));
    }
    if (impl.has_ball) safe = std::min(safe, impl.BallExit(x, dir) * (1.0 - 1e-12));
    const double probe = speed > 0 ? probe_px / speed : length;
    if (safe >= probe) {
      s += safe;
      continue;
    }
    s = std::min(length, s + probe);
    const Eigen::Vector3d y = from + s * dir;
    // A probe point that every view certifies is inside (each view classifies it inside, and it
    // is inside the bounds), and the march would end there on the certificate: it ends here,
    // without the hull test. The views that certify it are marked as the next step would mark
    // them. (Table lookups, not field reads: not counted in `projections`.)
    if (use_certificate && WithinBoundsWithMargin(impl, y)) {
      bool all = true;
      for (std::size_t k = 0; k < nv && all; ++k) {
        ViewState& view = state[k];
        if (view.certified) continue;
        const Eigen::Vector3d h = impl.views[k].M * y + impl.views[k].m;
        all = h.z() > 1e-12 && Certifies(certificate->views[k], h);
        if (all) {
          view.certified = true;
          --uncertified;
        }
      }
      if (all) break;
    }
    // The probe: hull.Contains (the same reads), with every view's image and class kept for the
    // next step, which starts from this point.
    inside = impl.WithinBounds(y);
    bool seen = false;
    for (std::size_t k = 0; k < nv && inside; ++k) {
      ViewState& view = state[k];
      ++reads;
      view.h0 = impl.views[k].M * y + impl.views[k].m;
      view.test = impl.Classify(impl.views[k], view.h0, &view.phi);
      inside = impl.CountsAsInside(view.test);
      seen = seen || view.test == ViewTest::kInside;
    }
    if (inside && !seen && impl.options.outside_image == OutsideImagePolicy::kIgnoreView) inside = false;
    classified = inside;
  }
  if (projections) *projections += reads;
  return inside ? kAll : s;
}

namespace {

// A bilinear cell's values (corners v00 at (0, 0), v10 at (1, 0), v01, v11) along the line
// (fx, fy) + s (ux, uy), s in [0, length]: a quadratic in s. Its smallest and largest value there
// and where they are.
struct AlongLine {
  double min, argmin, max, argmax;
};
AlongLine BilinearAlongLine(double v00, double v10, double v01, double v11, double fx, double fy, double ux, double uy,
                            double length) {
  const double d = v00 - v10 - v01 + v11;
  const double a = v00 + (v10 - v00) * fx + (v01 - v00) * fy + d * fx * fy;
  const double b = (v10 - v00) * ux + (v01 - v00) * uy + d * (fx * uy + fy * ux);
  const double c = d * ux * uy;
  auto f = [&](double s) { return a + s * (b + s * c); };
  AlongLine r{a, 0.0, a, 0.0};
  auto take = [&](double s) {
    const double value = f(s);
    if (value < r.min) r = AlongLine{value, s, r.max, r.argmax};
    if (value > r.max) r = AlongLine{r.min, r.argmin, value, s};
  };
  take(length);
  if (c != 0.0) {
    const double vertex = -b / (2.0 * c);
    if (vertex > 0.0 && vertex < length) take(vertex);
  }
  return r;
}

// Whether every point of the image segment (u, v) + s (ux, uy), s in [s0, s1], of a view lies
// where ClassifyInImage says kInside (kSubpixel). The segment is cut where it crosses the
// bilinear cells (padded pixel grid), and in each cell phi and the blurred mask are quadratics
// along it: a point whose phi exceeds margin_out is outside, the whole stretch is inside where
// phi stays below -margin_in, or where phi stays at most margin_out and the blurred mask at
// least 0.5 (without a blurred patch: where phi stays at most 0), and a point where the blurred
// mask is below 0.5 and phi is not below -margin_in is outside. A cell that none of these
// decides (the blurred mask below 0.5 only where phi is below -margin_in, which the margins
// leave to rounding) is sampled at 33 points. `reads` counts the cells.
bool StretchInside(const HullAccess::Impl& impl, const HullView& view, double u, double v, double ux, double uy,
                   double s0, double s1, std::uint64_t* reads) {
  const double x = u + 1.0, y = v + 1.0;  // padded coordinates
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const int max_cx = view.width, max_cy = view.height;  // cells x..x+1 of the padded grid
  int cx = std::clamp(static_cast<int>(std::floor(x + s0 * ux)), 0, max_cx);
  int cy = std::clamp(static_cast<int>(std::floor(y + s0 * uy)), 0, max_cy);
  const int step_x = ux > 0 ? 1 : -1, step_y = uy > 0 ? 1 : -1;
  const double out_q = 16.0 * view.margin_out, in_q = -16.0 * view.margin_in;  // in phi_q units
  // Whether 33 evenly spaced points of [a, b] are all inside (where the cell rules decide nothing).
  auto sampled_inside = [&](double a, double b) {
    for (int k = 0; k <= 32; ++k) {
      const double t = a + (b - a) * k / 32.0;
      ++*reads;
      if (impl.ClassifyInImage(view, u + t * ux, v + t * uy, nullptr) != ViewTest::kInside) return false;
    }
    return true;
  };
  double s = s0;
  // A stretch of length L crosses at most 2 L + 2 cells; the bound only guards against a cell
  // walk that rounding keeps from advancing (the rest is then sampled, below).
  const int max_cells = 2 * static_cast<int>(std::ceil(s1 - s0)) + 8;
  for (int cells = 0; cells < max_cells; ++cells) {
    // Where the line leaves the cell.
    const double next_x = ux != 0.0 ? ((step_x > 0 ? cx + 1 : cx) - x) / ux : kInf;
    const double next_y = uy != 0.0 ? ((step_y > 0 ? cy + 1 : cy) - y) / uy : kInf;
    const double end = std::max(s, std::min({s1, next_x, next_y}));
    ++*reads;
    const double fx = x + s * ux - cx, fy = y + s * uy - cy, length = end - s;
    const std::int16_t* p0 = view.phi_data + static_cast<std::ptrdiff_t>(cy) * view.phi_stride + cx;
    const std::int16_t* p1 = p0 + view.phi_stride;
    const AlongLine phi = BilinearAlongLine(p0[0], p0[1], p1[0], p1[1], fx, fy, ux, uy, length);
    if (phi.max > out_q) return false;
    if (!(phi.max < in_q)) {
      const HullView::BlurredPatch* patch = view.BlurredCellPatch(cx, cy);
      if (!patch) {
        if (phi.max > 0.0) return false;
      } else {
        const float* b0 = patch->data + (static_cast<std::ptrdiff_t>(cy - patch->y0) * patch->stride + (cx - patch->x0));
        const float* b1 = b0 + patch->stride;
        const AlongLine blurred = BilinearAlongLine(b0[0], b0[1], b1[0], b1[1], fx, fy, ux, uy, length);
        if (blurred.min < 0.5) {
          const double gx = fx + blurred.argmin * ux, gy = fy + blurred.argmin * uy;
          const double a0 = p0[0] + gx * (p0[1] - p0[0]), a1 = p1[0] + gx * (p1[1] - p1[0]);
          if (!(a0 + gy * (a1 - a0) < in_q) || !sampled_inside(s, end)) return false;
        }
      }
    }
    if (end >= s1) return true;
    if (next_x <= next_y) cx = std::clamp(cx + step_x, 0, max_cx);
    else cy = std::clamp(cy + step_y, 0, max_cy);
    s = end;
  }
  return sampled_inside(s, s1);
}

}  // namespace

bool SegmentInsideHullByViews(const VisualHullTest& hull, const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                              double probe_px, std::uint64_t* projections, int* first_view,
                              const StarCertificate* certificate) {
  const Impl& impl = HullAccess::Get(hull);
  // Nearest-pixel classes (kPixel) are marched in 3D.
  if (!impl.subpixel) return InsideRun(hull, from, to, probe_px, projections) == std::numeric_limits<double>::infinity();
  // The bounds are convex: the segment is within them when both ends are.
  if (!impl.WithinBounds(from) || !impl.WithinBounds(to)) return false;
  const std::size_t nv = impl.views.size();
  // Both ends' images. Under kIgnoreView a view does not veto a point outside its image, and the
  // points of the image segment inside the image form one stretch (the image is convex): that
  // stretch is marched, and a view that sees none of the segment is skipped. Every point of the
  // segment is then seen (inside its image) by some view when one view sees both ends. Segments
  // that reach behind a camera, or leave an image under another policy or with no view seeing
  // both ends, are marched in 3D (InsideRun), where the policy decides point by point.
  struct Ends {
    double ax, ay, bx, by;
    bool skip;
  };
  thread_local std::vector<Ends> ends;
  ends.resize(nv);
  const bool ignore = impl.options.outside_image == OutsideImagePolicy::kIgnoreView;
  bool some_view_sees_both = false, march_in_3d = false;
  for (std::size_t k = 0; k < nv && !march_in_3d; ++k) {
    const HullView& v = impl.views[k];
    const Eigen::Vector3d ha = v.M * from + v.m, hb = v.M * to + v.m;
    if (!(ha.z() > 1e-12 && hb.z() > 1e-12)) {
      march_in_3d = true;
      break;
    }
    Ends& e = ends[k];
    e = Ends{ha.x() / ha.z(), ha.y() / ha.z(), hb.x() / hb.z(), hb.y() / hb.z(), false};
    if (Impl::InImage(v, e.ax, e.ay) && Impl::InImage(v, e.bx, e.by)) {
      some_view_sees_both = true;
      continue;
    }
    if (!ignore) {
      march_in_3d = true;
      break;
    }
    // Liang-Barsky: the parameters [t0, t1] of a + t (b - a) inside the image's closed
    // rectangle, shrunk by 1e-7 px where the image's half-open one ends.
    const double dx = e.bx - e.ax, dy = e.by - e.ay;
    double t0 = 0.0, t1 = 1.0;
    auto clip = [&](double p, double q) {  // keeps p t <= q
      if (p == 0.0) return q >= 0.0;
      const double r = q / p;
      if (p < 0.0) t0 = std::max(t0, r);
      else t1 = std::min(t1, r);
      return t0 <= t1;
    };
    const double x_hi = v.width - 0.5 - 1e-7, y_hi = v.height - 0.5 - 1e-7;
    if (!(clip(-dx, e.ax + 0.5) && clip(dx, x_hi - e.ax) && clip(-dy, e.ay + 0.5) && clip(dy, y_hi - e.ay))) {
      e.skip = true;
      continue;
    }
    const double ax = e.ax, ay = e.ay;
    e.ax = std::clamp(ax + t0 * dx, -0.5, x_hi);
    e.ay = std::clamp(ay + t0 * dy, -0.5, y_hi);
    e.bx = std::clamp(ax + t1 * dx, -0.5, x_hi);
    e.by = std::clamp(ay + t1 * dy, -0.5, y_hi);
  }
  if (march_in_3d || !some_view_sees_both)
    return InsideRun(hull, from, to, probe_px, projections) == std::numeric_limits<double>::infinity();
  // A certificate around `to` spares each view the stretch it certifies: the image segment runs
  // straight toward the target's image, so all of its points lie in one direction from there,
  // and those nearer than that direction's certified radius are inside in that view.
  const bool use_certificate = certificate && certificate->target == to && certificate->views.size() == nv;
  // Each view's image segment from a to b: steps its field certifies inside, else the next
  // probe_px pixels tested exactly (StretchInside).
  std::uint64_t reads = 0;
  auto view_inside = [&](std::size_t k) {
    const HullView& v = impl.views[k];
    const Ends& e = ends[k];
    if (e.skip) return true;
    const double dx = e.bx - e.ax, dy = e.by - e.ay;
    const double length = std::sqrt(dx * dx + dy * dy);
    double march = length;  // the part of it to march: all but what the certificate certifies
    if (use_certificate && certificate->views[k].valid) {
      // a (also where clipped) lies on the line from the target's image in the direction of
      // a; a point of the segment at t from a is d - t from the target's image. The certified
      // points (nearer than r) are left out; 1e-6 px more is marched for the rounding of d.
      const StarCertificate::View& cv = certificate->views[k];
      const double ox = e.ax - cv.cx, oy = e.ay - cv.cy;
      const double d2 = ox * ox + oy * oy;
      const double r2 = std::max(cv.disc2, static_cast<double>(cv.bin_r2[PolarBin(ox, oy)]));
      if (d2 < r2) return true;  // a itself is certified: so is every point of the segment
      march = std::min(length, std::sqrt(d2) - std::sqrt(r2) + 1e-6);
    }
    double phi = 0.0;
    ++reads;
    if (impl.ClassifyInImage(v, e.ax, e.ay, &phi) != ViewTest::kInside) return false;
    if (!(length > 0)) return true;
    const double ux = dx / length, uy = dy / length;
    double t = 0.0;
    // Steps the field certifies, and where it certifies less than probe_px the next probe_px
    // of the segment tested exactly, cell by cell (StretchInside).
    for (int steps = 0; steps < 100000; ++steps) {
      const double safe = impl.SafeInsideImageDistance(v, phi);
      const bool certified = safe >= probe_px;
      const double next = std::min(march, t + (certified ? safe : probe_px));
      if (!certified && !StretchInside(impl, v, e.ax, e.ay, ux, uy, t, next, &reads)) return false;
      if (next >= march) return true;
      t = next;
      ++reads;
      // The point is inside (certified or tested); only its phi decides the next step: below
      // -margin_in a certified one, else the next stretch tested exactly (where ClassifyInImage
      // could only say what StretchInside checks anyway).
      phi = impl.PhiInImage(v, e.ax + t * ux, e.ay + t * uy);
    }
    return true;  // a march that never ends is taken as inside (nothing disproved it)
  };
  const std::size_t start = first_view ? static_cast<std::size_t>(*first_view) % nv : 0;
  bool inside = true;
  for (std::size_t j = 0; j < nv && inside; ++j) {
    const std::size_t k = start + j < nv ? start + j : start + j - nv;
    inside = view_inside(k);
    if (!inside && first_view) *first_view = static_cast<int>(k);
  }
  if (projections) *projections += reads;
  return inside;
}

}  // namespace fvg::recon_detail
