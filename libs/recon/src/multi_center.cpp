#include "fvg/recon/multi_center.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <mutex>
#include <sstream>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include "coarse_carve.h"
#include "compression_rays.h"
#include "fvg/core/error.h"
#include "fvg/core/progress.h"
#include "fvg/recon/sphere_grid.h"

namespace fvg {

bool CoverageOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (max_centers < 1 || max_centers > 64) return fail("max_centers must be in 1..64");
  if (!(min_uncovered_fraction >= 0.0 && min_uncovered_fraction <= 1.0))
    return fail("min_uncovered_fraction must be in [0, 1]");
  if (!(probe_px > 0.0 && probe_px <= 10.0)) return fail("probe_px must be in (0, 10]");
  if (candidate_count < 1 || sample_count < 1) return fail("candidate_count and sample_count must be >= 1");
  if (!(cover_reach >= 0.5 && cover_reach <= 10.0)) return fail("cover_reach must be in [0.5, 10]");
  return true;
}

struct MultiCenterCompression::Impl {
  enum Class : std::uint8_t { kPending = 0, kSurface = 1, kHidden = 2, kLostRay = 3, kDuplicate = 4 };

  struct Grid {
    std::unique_ptr<SphereCompression> compression;
    // The compression's topology (it owns it), read without copying its shared_ptr: the
    // classification's parallel loops look it up per point, and a copy per point would have both
    // threads writing its reference count.
    const SurfaceTopology* grid_topology = nullptr;
    Eigen::Vector3d center = Eigen::Vector3d::Zero();
    double radius = 0.0;
    double depth = 0.0;
    bool classified = false;
    std::vector<std::uint8_t> cls;
    std::vector<Eigen::Vector3d> inner;  // hidden points: the first point inside, near the surface
    std::vector<double> chord;           // hidden points: inside run from `inner` toward the centre
    std::size_t covered = 0;
    // Bumped whenever what the merged surface shows of this grid changes (a compression step,
    // its classification); its normals are kept for that revision (Snapshot).
    std::uint64_t revision = 0;
    mutable std::uint64_t normals_revision = ~std::uint64_t{0};
    mutable std::vector<Eigen::Vector3d> normals;
  };

  std::shared_ptr<const VisualHullTest> hull;
  SphereCompressionOptions options;
  CoverageOptions coverage;
  std::vector<Grid> grids;
  int n = 0;
  std::size_t per_grid = 0;
  int iteration = 0;
  bool finished = false;
  MultiCenterSummary summary;
  std::vector<std::uint8_t> main_covered;  // main-grid hidden point represented by a further centre
  std::shared_ptr<const SurfaceTopology> topology;  // blocks (stitched once finished)
  mutable std::mutex snapshot_mutex;  // Snapshot() fills the grids' normal caches

  void AddGrid(const Eigen::Vector3d& center, double radius) {
    Grid g;
    g.center = center;
    g.radius = radius;
    g.depth = recon_detail::InsideDepth(*hull, center);
    g.compression = std::make_unique<SphereCompression>(hull, center, radius, options);
    g.grid_topology = g.compression->Topology().get();
    if (grids.empty()) {
      n = g.grid_topology->grid_resolution;
      per_grid = g.grid_topology->size();
    }
    g.cls.assign(per_grid, kPending);
    grids.push_back(std::move(g));
    topology = std::make_shared<const SurfaceTopology>(MakeCubeSphereBlocks(n, static_cast<int>(grids.size())));
  }

  double Spacing(const Eigen::Vector3d& p, const Grid& g) const { return (p - g.center).norm() * 0.5 * M_PI / n; }

  // Whether grid `b` (classified) samples the surface at p: one of its surface points along a
  // ray within one grid spacing of p's direction from its centre, at p's distance from it to
  // within cover_reach grid spacings.
  bool Represented(const Eigen::Vector3d& p, std::size_t b) const {
    const Grid& g = grids[b];
    const Eigen::Vector3d d = p - g.center;
    const double distance = d.norm();
    if (!(distance > 0)) return false;
    const Eigen::Vector3d u = d / distance;
    const int j = CubeSphereIndexFromDirection(u, n);
    const double angular_spacing = 0.5 * M_PI / n;
    const double cos_max = std::cos(angular_spacing);
    const double depth_window = coverage.cover_reach * angular_spacing * distance;
    const auto& positions = g.compression->Positions();
    const SurfaceTopology& one = *g.grid_topology;
    auto near = [&](int k) {
      if (k < 0 || g.cls[k] != kSurface) return false;
      const Eigen::Vector3d q = positions[k] - g.center;
      const double qn = q.norm();
      return qn > 0 && q.dot(u) >= cos_max * qn && std::abs(qn - distance) <= depth_window;
    };
    if (near(j)) return true;
    for (int k : one.neighbors[j])
      if (near(k)) return true;
    return false;
  }

  // Classifies the current grid's rays (see the header) and updates the coverage of the main grid.
  void Classify(Grid& g, std::size_t index) {
    const auto& positions = g.compression->Positions();
    const auto& states = g.compression->States();
    g.inner.assign(per_grid, Eigen::Vector3d::Zero());
    g.chord.assign(per_grid, 0.0);
    const double tolerance = options.tolerance_px;
    // Points in parallel (each class depends on that point alone; the hull test is read-only).
    // First the classes that need no march, and which points need one.
    std::vector<std::uint8_t> march(per_grid, 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, per_grid), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t i = r.begin(); i < r.end(); ++i) {
        if (states[i] != PointState::kFixed) {
          g.cls[i] = kLostRay;  // lost, or unfinished (max iterations): not on the surface
          continue;
        }
        // A further centre's point that an earlier centre already samples is dropped whatever it
        // sees (checked first: it is cheaper than the visibility march).
        if (index > 0 && RepresentedByEarlier(positions[i], index)) {
          g.cls[i] = kDuplicate;
          continue;
        }
        if (!((g.center - positions[i]).norm() > 0)) {
          g.cls[i] = kSurface;
          continue;
        }
        march[i] = 1;
      }
    });
    // The polar tables around the centre, when a segment is to be marched.
    recon_detail::StarCertificate certificate;
    const bool use_star =
        coverage.star_certificates && std::find(march.begin(), march.end(), 1) != march.end();
    if (use_star)
      certificate = recon_detail::MakeStarCertificate(*hull, g.center, CompressionAccess::PolarTables(*g.compression));
    const recon_detail::StarCertificate* star = use_star ? &certificate : nullptr;
    const std::uint64_t reads = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, per_grid), std::uint64_t{0},
        [&](const tbb::blocked_range<std::size_t>& r, std::uint64_t reads) {
          int rejecting_view = 0;
          for (std::size_t i = r.begin(); i < r.end(); ++i) {
            if (!march[i]) continue;
            const Eigen::Vector3d& p = positions[i];
            const Eigen::Vector3d to_center = g.center - p;
            const double length = to_center.norm();
            const Eigen::Vector3d u = to_center / length;
            // The fixed point is within the tolerance of the crossing; start from the first probe
            // inside the hull within 4 x tolerance of it (inward).
            const double ppm = hull->PixelsPerMetre(p, u);
            const double probe = ppm > 0 ? 0.5 * tolerance / ppm : 1e-4 * length;
            Eigen::Vector3d start = p;
            bool start_inside = false;
            for (int k = 0; k <= 8 && !start_inside; ++k) {
              start = p + std::min(length, k * probe) * u;
              start_inside = hull->Contains(start, &reads);
            }
            // Seen from the centre when the march to it finds no probe outside. Where every point
            // of the segment is inside (tested view by view and exactly, which is cheaper: the
            // views that certify its end leave out what they certify) the march would find none;
            // the others are marched. Neighbouring points mostly leave through the same view.
            const bool inside = start_inside && recon_detail::SegmentInsideHullByViews(
                                                    *hull, start, g.center, coverage.probe_px, &reads, &rejecting_view, star);
            const double run = inside ? std::numeric_limits<double>::infinity()
                                      : recon_detail::InsideRun(*hull, start, g.center, coverage.probe_px, &reads,
                                                                star, start_inside);
            if (run == std::numeric_limits<double>::infinity()) {
              g.cls[i] = kSurface;
            } else {
              g.cls[i] = kHidden;
              g.inner[i] = start;
              g.chord[i] = run;
            }
          }
          return reads;
        },
        std::plus<>());
    summary.projections_tested += reads;
    g.classified = true;
    ++g.revision;
    if (index == 0) {
      main_covered.assign(per_grid, 0);
    } else {
      for (std::size_t i = 0; i < per_grid; ++i)
        if (grids[0].cls[i] == kHidden && !main_covered[i] && Represented(grids[0].compression->Positions()[i], index)) {
          main_covered[i] = 1;
          ++g.covered;
        }
    }
  }

  bool RepresentedByEarlier(const Eigen::Vector3d& p, std::size_t index) const {
    for (std::size_t b = 0; b < index; ++b)
      if (Represented(p, b)) return true;
    return false;
  }

  std::vector<std::size_t> Uncovered() const {
    std::vector<std::size_t> out;
    const Grid& main = grids[0];
    for (std::size_t i = 0; i < per_grid; ++i)
      if (main.cls[i] == kHidden && !main_covered[i]) out.push_back(i);
    return out;
  }

  // The next centre: among candidates (the deepest point on the inside chord of evenly spread
  // uncovered points), the one that sees most of a sample of them. false when none sees any.
  bool PlanNextCenter(const std::vector<std::size_t>& uncovered, Eigen::Vector3d* center) {
    const Grid& main = grids[0];
    auto spread = [&](std::size_t count) {
      std::vector<std::size_t> pick;
      const std::size_t m = uncovered.size();
      for (std::size_t k = 0; k < std::min(count, m); ++k) pick.push_back(uncovered[(k * m) / std::min(count, m)]);
      return pick;
    };
    const std::vector<std::size_t> candidates_from = spread(static_cast<std::size_t>(coverage.candidate_count));
    const std::vector<std::size_t> samples = spread(static_cast<std::size_t>(coverage.sample_count));
    // Candidates: the deepest of 9 points along the chord, then a climb that stays within a
    // chord's length of it (each on its own, in parallel; kept in the order of candidates_from).
    struct Candidate {
      bool found = false;
      Eigen::Vector3d center = Eigen::Vector3d::Zero();
      double depth = 0.0;
      std::uint64_t reads = 0;
    };
    std::vector<Candidate> found(candidates_from.size());
    tbb::parallel_for(std::size_t{0}, candidates_from.size(), [&](std::size_t k) {
      const std::size_t i = candidates_from[k];
      const Eigen::Vector3d& a = main.inner[i];
      const Eigen::Vector3d u = (main.center - a).normalized();
      const double chord = std::min(main.chord[i], (main.center - a).norm());
      if (!(chord > 0)) return;
      Eigen::Vector3d start = a;
      double start_depth = -std::numeric_limits<double>::infinity();
      int first_view = 0;
      for (int step = 1; step <= 9; ++step) {
        const Eigen::Vector3d x = a + (step / 10.0) * chord * u;
        const double d = recon_detail::InsideDepthAbove(*hull, x, start_depth, &first_view);
        if (d > start_depth) {
          start_depth = d;
          start = x;
        }
      }
      if (!(start_depth > 0)) return;
      Candidate& c = found[k];
      c.center = recon_detail::ClimbInsideDepth(*hull, start, 0.25 * chord, 0.002 * chord, chord, &c.depth);
      c.found = c.depth > 0 && hull->Contains(c.center, &c.reads);
    });
    std::uint64_t reads = 0;
    std::vector<std::pair<Eigen::Vector3d, double>> candidates;
    double deepest = 0;
    for (const Candidate& c : found) {
      reads += c.reads;
      if (!c.found) continue;
      candidates.emplace_back(c.center, c.depth);
      deepest = std::max(deepest, c.depth);
    }
    // Shallow centres (near the surface) see little and slow the compression: only those at
    // least a quarter as deep as the deepest candidate compete.
    int best_score = 0;
    Eigen::Vector3d best = Eigen::Vector3d::Zero();
    constexpr std::size_t kBlock = 16;  // samples marched in parallel between two bound checks
    // Per sample, the view that rejected its segment to the last candidate: tried first for the
    // next one (a sample's segments to nearby candidates mostly leave through the same view).
    std::vector<int> rejecting_view(samples.size(), 0);
    for (const auto& [c, depth] : candidates) {
      if (depth < 0.25 * deepest) continue;
      // Not again where a centre is already (it would see the same).
      bool taken = false;
      for (const Grid& g : grids) taken = taken || (g.center - c).norm() < std::max(depth, 0.0);
      if (taken) continue;
      // Only a higher score than the best so far wins: a candidate that cannot reach it even if
      // it sees every sample still to test is dropped there (checked after each block, so the
      // winner is the one a sample-by-sample test picks).
      int score = 0;
      for (std::size_t begin = 0; begin < samples.size(); begin += kBlock) {
        if (score + static_cast<int>(samples.size() - begin) <= best_score) break;
        const std::size_t end = std::min(samples.size(), begin + kBlock);
        std::vector<std::uint64_t> block_reads(end - begin, 0);
        std::vector<std::uint8_t> seen(end - begin, 0);
        tbb::parallel_for(begin, end, [&](std::size_t k) {
          const Eigen::Vector3d& from = main.inner[samples[k]];
          seen[k - begin] = recon_detail::SegmentInsideHullByViews(*hull, from, c, coverage.probe_px,
                                                                   &block_reads[k - begin], &rejecting_view[k]);
        });
        for (std::size_t k = 0; k < seen.size(); ++k) {
          score += seen[k];
          reads += block_reads[k];
        }
      }
      if (score > best_score) {
        best_score = score;
        best = c;
      }
    }
    summary.projections_tested += reads;
    if (best_score == 0) return false;
    *center = best;
    return true;
  }

  void Finish() {
    finished = true;
    MultiCenterSummary& s = summary;
    s.centers.clear();
    s.points_total = per_grid * grids.size();
    s.points_fixed = 0;
    s.iterations = iteration;
    s.main_rays = per_grid;
    s.points_moving = 0;
    s.termination = CompressionTermination::kAllFixedOrLost;
    for (std::size_t b = 0; b < grids.size(); ++b) {
      const Grid& g = grids[b];
      CenterSummary c;
      c.center = g.center;
      c.radius = g.radius;
      c.depth_m = g.depth;
      c.rays = per_grid;
      c.compression = g.compression->Summary();
      c.covered = g.covered;
      if (coverage.enabled) {
        for (std::uint8_t k : g.cls) {
          c.surface += k == kSurface;
          c.hidden += k == kHidden;
          c.lost += k == kLostRay;
          c.duplicates += k == kDuplicate;
        }
      } else {
        c.surface = c.compression.points_fixed;
        c.lost = c.compression.points_lost + c.compression.points_moving;
      }
      s.points_fixed += c.surface;
      s.points_moving += c.compression.points_moving;
      s.projections_tested += c.compression.projections_tested;
      if (c.compression.termination == CompressionTermination::kMaxIterations)
        s.termination = CompressionTermination::kMaxIterations;
      s.centers.push_back(c);
    }
    const Grid& main = grids[0];
    s.lost_never_entered = s.centers[0].lost;
    s.lost_hidden = 0;
    if (coverage.enabled)
      for (std::size_t i = 0; i < per_grid; ++i) s.lost_hidden += main.cls[i] == kHidden && !main_covered[i];
    s.points_lost = s.lost_never_entered + s.lost_hidden;
    s.lost_fraction = per_grid ? static_cast<double>(s.points_lost) / per_grid : 0.0;
    std::ostringstream os;
    os << ToString(s.termination) << ": " << s.points_fixed << " surface points from " << grids.size()
       << (grids.size() == 1 ? " centre" : " centres") << "; " << s.points_lost << " of " << per_grid
       << " main rays lost (" << s.lost_never_entered << " never entered the hull, " << s.lost_hidden
       << " hidden from the main centre and seen by no further centre)";
    s.message = os.str();
    if (coverage.enabled && grids.size() > 1) {
      std::vector<Eigen::Vector3d> centers;
      for (const Grid& g : grids) centers.push_back(g.center);
      std::vector<Eigen::Vector3d> positions;
      std::vector<PointState> states;
      Merged(&positions, &states);
      topology = std::make_shared<const SurfaceTopology>(StitchCubeSphereBlocks(*topology, centers, positions, states));
    }
  }

  // Positions and states of the merged surface (see the header).
  void Merged(std::vector<Eigen::Vector3d>* positions, std::vector<PointState>* states) const {
    positions->clear();
    states->clear();
    positions->reserve(per_grid * grids.size());
    states->reserve(per_grid * grids.size());
    for (const Grid& g : grids) {
      const auto& p = g.compression->Positions();
      const auto& st = g.compression->States();
      for (std::size_t i = 0; i < per_grid; ++i) {
        if (!coverage.enabled || !g.classified) {
          positions->push_back(p[i]);
          states->push_back(st[i]);
        } else if (g.cls[i] == kSurface) {
          positions->push_back(p[i]);
          states->push_back(PointState::kFixed);
        } else {
          positions->push_back(g.center);
          states->push_back(PointState::kLost);
        }
      }
    }
  }
};

MultiCenterCompression::MultiCenterCompression(std::shared_ptr<const VisualHullTest> hull,
                                               const Eigen::Vector3d& main_center, double radius,
                                               const SphereCompressionOptions& compression,
                                               const CoverageOptions& coverage)
    : impl_(std::make_unique<Impl>()) {
  std::string why;
  Require(coverage.Check(&why), "coverage options: ", why);
  Require(hull != nullptr, "multi-centre compression: no hull test");
  impl_->hull = std::move(hull);
  impl_->options = compression;
  impl_->coverage = coverage;
  const Stopwatch watch;
  impl_->AddGrid(main_center, radius);
  impl_->summary.time_ms = watch.ElapsedMs();
}

MultiCenterCompression::~MultiCenterCompression() = default;

bool MultiCenterCompression::Step() {
  Impl& m = *impl_;
  if (m.finished) return false;
  const Stopwatch step_watch;
  const bool more = StepOnce();
  m.summary.time_ms += step_watch.ElapsedMs();
  return more;
}

bool MultiCenterCompression::StepOnce() {
  Impl& m = *impl_;
  auto& g = m.grids.back();
  ++m.iteration;
  if (!g.compression->Done()) {
    g.compression->Step();
    ++g.revision;
    if (!m.coverage.enabled && g.compression->Done()) m.Finish();
    return !m.finished;
  }
  const Stopwatch watch;
  m.Classify(g, m.grids.size() - 1);
  const std::vector<std::size_t> uncovered = m.Uncovered();
  const double threshold = m.coverage.min_uncovered_fraction * m.per_grid;
  bool added = false;
  // A further centre that covered (almost) nothing new ends the search: the rest is seen by no
  // centre the candidates offer.
  const bool progress = m.grids.size() == 1 || m.grids.back().covered > std::max(1.0, threshold);
  if (progress && static_cast<int>(m.grids.size()) < m.coverage.max_centers && !uncovered.empty() &&
      uncovered.size() > threshold) {
    Eigen::Vector3d next;
    if (m.PlanNextCenter(uncovered, &next)) {
      // A sphere around the next centre that holds the main one (hence the hull).
      m.AddGrid(next, m.grids[0].radius + (next - m.grids[0].center).norm());
      added = true;
    }
  }
  m.summary.classify_ms += watch.ElapsedMs();
  if (!added) m.Finish();
  return !m.finished;
}

bool MultiCenterCompression::Done() const { return impl_->finished; }

std::shared_ptr<const SurfaceSnapshot> MultiCenterCompression::Snapshot() const {
  const Impl& m = *impl_;
  const std::lock_guard<std::mutex> lock(m.snapshot_mutex);
  auto s = std::make_shared<SurfaceSnapshot>();
  s->iteration = m.iteration;
  s->final = m.finished;
  s->center = m.grids[0].center;
  for (const auto& g : m.grids) s->centers.push_back(g.center);
  m.Merged(&s->positions, &s->states);
  s->topology = m.topology;
  if (m.options.compute_normals) {
    // Each block's own rings (the stitched links are not cyclic).
    const SurfaceTopology& blocks = m.topology->grid_count == 1 ? *m.topology : *m.grids[0].compression->Topology();
    const std::size_t count = s->positions.size();
    s->normals.resize(count);
    std::vector<bool> usable(m.per_grid);
    std::vector<Eigen::Vector3d> local(m.per_grid);
    for (std::size_t b = 0; b < m.grids.size(); ++b) {
      const std::size_t base = b * m.per_grid;
      const Impl::Grid& g = m.grids[b];
      // A grid whose merged points are as at the last snapshot has the same normals (they
      // depend on its own points alone): computed once per revision.
      if (g.normals_revision != g.revision) {
        for (std::size_t i = 0; i < m.per_grid; ++i) {
          usable[i] = s->states[base + i] == PointState::kFixed;
          local[i] = s->positions[base + i];
        }
        g.normals.resize(m.per_grid);
        // Each normal from its own ring (read-only inputs): in parallel.
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, m.per_grid, 256), [&](const tbb::blocked_range<std::size_t>& r) {
          for (std::size_t i = r.begin(); i < r.end(); ++i) {
            const Eigen::Vector3d& radial = blocks.directions[i];
            g.normals[i] = usable[i] ? GridNormal(blocks, local, static_cast<int>(i), usable, radial) : radial;
          }
        });
        g.normals_revision = g.revision;
      }
      std::copy(g.normals.begin(), g.normals.end(), s->normals.begin() + static_cast<std::ptrdiff_t>(base));
    }
  }
  return s;
}

MultiCenterSummary MultiCenterCompression::Run(
    const std::function<void(std::shared_ptr<const SurfaceSnapshot>)>& on_snapshot) {
  if (on_snapshot && impl_->iteration == 0) on_snapshot(Snapshot());
  while (Step()) {
    if (on_snapshot) on_snapshot(Snapshot());
  }
  if (on_snapshot) on_snapshot(Snapshot());
  return impl_->summary;
}

const MultiCenterSummary& MultiCenterCompression::Summary() const { return impl_->summary; }
const SphereCompressionSummary& MultiCenterCompression::MainSummary() const {
  return impl_->grids[0].compression->Summary();
}
int MultiCenterCompression::GridResolution() const { return impl_->n; }

std::shared_ptr<const SurfaceSnapshot> CompressSphereCovered(std::shared_ptr<const VisualHullTest> hull,
                                                             const Eigen::Vector3d& center, double radius,
                                                             const SphereCompressionOptions& compression,
                                                             const CoverageOptions& coverage,
                                                             MultiCenterSummary* summary) {
  MultiCenterCompression c(std::move(hull), center, radius, compression, coverage);
  c.Run();
  if (summary) *summary = c.Summary();
  return c.Snapshot();
}

}  // namespace fvg
