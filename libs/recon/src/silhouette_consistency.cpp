#include "fvg/recon/silhouette_consistency.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "coarse_carve.h"
#include "fvg/core/error.h"
#include "fvg/core/progress.h"
#include "fvg/silhouette/silhouette.h"
#include "hull_internal.h"

namespace fvg {

bool ConsistencyOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (voxel_resolution < 8 || voxel_resolution > 512) return fail("voxel_resolution must be in 8..512");
  if (!(suspect_fraction > 0 && suspect_fraction < 1)) return fail("suspect_fraction must be in (0, 1)");
  if (!(suspect_depth > 0 && suspect_depth < 1)) return fail("suspect_depth must be in (0, 1)");
  if (!(hole_confirmation > 0 && hole_confirmation <= 1)) return fail("hole_confirmation must be in (0, 1]");
  return true;
}

namespace {

using recon_detail::CoarseCarve;
using recon_detail::VoxelBox;

bool Kept(const CoarseCarve& c, std::size_t i) { return c.excluded_by[i] == 0 && c.seen_by[i] > 0; }

// Carve of the cube around the sphere, then again at `resolution` in the box of the kept voxels.
CoarseCarve CarveAroundHull(const VisualHullTest& hull, const Eigen::Vector3d& center, double radius, int resolution) {
  const Eigen::Vector3d r = Eigen::Vector3d::Constant(radius);
  const VoxelBox coarse_box = recon_detail::MakeVoxelBox(center - r, center + r, 24);
  const CoarseCarve coarse = recon_detail::CarveCoarse(hull, coarse_box, true);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (std::size_t i = 0; i < coarse_box.size(); ++i)
    if (Kept(coarse, i)) {
      lo = lo.cwiseMin(coarse_box.Center(i));
      hi = hi.cwiseMax(coarse_box.Center(i));
    }
  if (!(lo.x() <= hi.x())) return coarse;
  const Eigen::Vector3d pad = Eigen::Vector3d::Constant(coarse_box.step);
  const VoxelBox fine_box = recon_detail::MakeVoxelBox(lo - pad, hi + pad, resolution);
  return recon_detail::CarveCoarse(hull, fine_box, true);
}

double Focal(const Camera& c) { return 0.5 * (c.intrinsics.fx + c.intrinsics.fy); }

// Flood fill over 6-neighbours: labels of `member`, sizes.
std::vector<int> Components(const VoxelBox& box, const std::vector<std::uint8_t>& member, std::vector<std::size_t>* sizes) {
  std::vector<int> label(box.size(), 0);
  sizes->assign(1, 0);
  std::vector<std::size_t> stack;
  for (std::size_t seed = 0; seed < box.size(); ++seed) {
    if (!member[seed] || label[seed]) continue;
    const int id = static_cast<int>(sizes->size());
    sizes->push_back(0);
    stack.assign(1, seed);
    label[seed] = id;
    while (!stack.empty()) {
      const std::size_t i = stack.back();
      stack.pop_back();
      ++(*sizes)[id];
      const int x = static_cast<int>(i % box.nx), y = static_cast<int>((i / box.nx) % box.ny),
                z = static_cast<int>(i / (static_cast<std::size_t>(box.nx) * box.ny));
      const int nb[6][3] = {{x - 1, y, z}, {x + 1, y, z}, {x, y - 1, z}, {x, y + 1, z}, {x, y, z - 1}, {x, y, z + 1}};
      for (const auto& q : nb) {
        if (q[0] < 0 || q[1] < 0 || q[2] < 0 || q[0] >= box.nx || q[1] >= box.ny || q[2] >= box.nz) continue;
        const std::size_t j = box.Index(q[0], q[1], q[2]);
        if (member[j] && !label[j]) {
          label[j] = id;
          stack.push_back(j);
        }
      }
    }
  }
  return label;
}

std::vector<std::uint8_t> LargeComponents(const VoxelBox& box, const std::vector<std::uint8_t>& member, double fraction) {
  std::vector<std::size_t> sizes;
  const std::vector<int> label = Components(box, member, &sizes);
  const std::size_t largest = sizes.size() > 1 ? *std::max_element(sizes.begin() + 1, sizes.end()) : 0;
  std::vector<std::uint8_t> out(box.size(), 0);
  for (std::size_t i = 0; i < box.size(); ++i) out[i] = label[i] && sizes[label[i]] >= fraction * largest;
  return out;
}


}  // namespace

SilhouetteConsistency CheckSilhouetteConsistency(const std::vector<Camera>& cameras, const std::vector<cv::Mat>& masks,
                                                 const std::vector<std::string>& names, const Eigen::Vector3d& center,
                                                 double radius, const VisualHullTestOptions& hull_options,
                                                 const ConsistencyOptions& options) {
  std::string why;
  Require(options.Check(&why), "consistency options: ", why);
  Require(radius > 0 && center.allFinite(), "consistency: invalid bounding sphere");
  const Stopwatch watch;
  VisualHullTestOptions plain = hull_options;
  plain.support_plane.reset();  // the views alone
  const VisualHullTest hull(cameras, masks, plain);
  const auto& impl = HullAccess::Get(hull);
  const CoarseCarve carve = CarveAroundHull(hull, center, radius, options.voxel_resolution);
  const VoxelBox& box = carve.box;
  SilhouetteConsistency out;
  out.voxel_m = box.step;
  out.nx = box.nx, out.ny = box.ny, out.nz = box.nz;
  const std::size_t views = cameras.size();
  const double ball = 0.5 * std::sqrt(3.0) * box.step;
  // The hull of all views: its connected parts of at least a tenth of the largest (floating
  // bits that no view happens to carve, e.g. where few views see, are left out).
  const std::vector<std::uint8_t> hull_all = [&] {
    std::vector<std::uint8_t> member(box.size(), 0);
    for (std::size_t i = 0; i < box.size(); ++i) member[i] = Kept(carve, i);
    return LargeComponents(box, member, 0.1);
  }();
  // Its boundary voxels, and per view the voxels that only that view excludes.
  auto neighbours = [&](std::size_t i, std::size_t out_indices[6]) {
    const int x = static_cast<int>(i % box.nx), y = static_cast<int>((i / box.nx) % box.ny),
              z = static_cast<int>(i / (static_cast<std::size_t>(box.nx) * box.ny));
    const int nb[6][3] = {{x - 1, y, z}, {x + 1, y, z}, {x, y - 1, z}, {x, y + 1, z}, {x, y, z - 1}, {x, y, z + 1}};
    int count = 0;
    for (const auto& q : nb)
      if (q[0] >= 0 && q[1] >= 0 && q[2] >= 0 && q[0] < box.nx && q[1] < box.ny && q[2] < box.nz)
        out_indices[count++] = box.Index(q[0], q[1], q[2]);
    return count;
  };
  std::vector<std::size_t> shell;
  std::vector<std::vector<std::size_t>> only_by(views);
  // "Kept by every other view" needs evidence: at least half of the other views see the voxel
  // (inside their images). Where fewer do (beyond most frames), a view that carves alone
  // carves what the others cannot judge.
  const int min_seen = 1 + std::max(1, static_cast<int>(std::ceil(0.5 * (static_cast<double>(views) - 1))));
  for (std::size_t i = 0; i < box.size(); ++i) {
    if (hull_all[i]) {
      std::size_t nb[6];
      const int count = neighbours(i, nb);
      bool boundary = count < 6;
      for (int k = 0; k < count && !boundary; ++k) boundary = !hull_all[nb[k]];
      if (boundary) shell.push_back(i);
    } else if (carve.excluded_by[i] == 1 && carve.seen_by[i] >= min_seen) {
      only_by[carve.first_excluder[i]].push_back(i);
    }
  }
  out.hull_voxels = 0;
  for (std::size_t i = 0; i < box.size(); ++i) out.hull_voxels += hull_all[i];
  // The projection of voxels into a view: their centres marked, then dilated by the voxels' ball
  // radius (adjacent centres project closer than two radii, and a closed shell projects onto the
  // whole solid's silhouette).
  auto mark = [&](const HullView& hv, const std::vector<std::size_t>& voxels, cv::Mat* marks,
                  std::vector<double>* footprints) {
    for (std::size_t i : voxels) {
      const Eigen::Vector3d h = hv.M * box.Center(i) + hv.m;
      if (!(h.z() > 1e-9)) continue;
      const int u = static_cast<int>(std::lround(h.x() / h.z())), w = static_cast<int>(std::lround(h.y() / h.z()));
      if (footprints && footprints->size() < 4096) footprints->push_back(ball * Focal(hv.camera) / h.z());
      if (u >= 0 && w >= 0 && u < hv.width && w < hv.height) marks->at<std::uint8_t>(w, u) = 255;
    }
  };
  std::vector<double> carved;
  std::vector<std::uint8_t> attached(box.size(), 0);
  Progress progress("silhouette consistency", views, true, "views");
  progress.SetFirstLineAfter(1.0);
  for (std::size_t v = 0; v < views; ++v) {
    const HullView& hv = impl.views[v];
    ViewConsistency vc;
    vc.name = v < names.size() ? names[v] : "view " + std::to_string(v);
    // The others' hull = the hull of all views + what only view v excludes, where attached to it.
    std::vector<std::size_t> extra, stack;
    for (std::size_t i : only_by[v]) attached[i] = 1;  // candidate
    for (std::size_t i : only_by[v]) {
      std::size_t nb[6];
      const int count = neighbours(i, nb);
      bool touches = false;
      for (int k = 0; k < count && !touches; ++k) touches = hull_all[nb[k]] != 0;
      if (touches && attached[i] == 1) {
        attached[i] = 2;
        stack.push_back(i);
      }
    }
    while (!stack.empty()) {
      const std::size_t i = stack.back();
      stack.pop_back();
      extra.push_back(i);
      std::size_t nb[6];
      const int count = neighbours(i, nb);
      for (int k = 0; k < count; ++k)
        if (attached[nb[k]] == 1) {
          attached[nb[k]] = 2;
          stack.push_back(nb[k]);
        }
    }
    for (std::size_t i : only_by[v]) attached[i] = 0;
    cv::Mat own(hv.height, hv.width, CV_8UC1, cv::Scalar(0));
    std::vector<double> footprints;
    mark(hv, shell, &own, &footprints);
    cv::Mat extra_marks(hv.height, hv.width, CV_8UC1, cv::Scalar(0));
    mark(hv, extra, &extra_marks, nullptr);
    std::nth_element(footprints.begin(), footprints.begin() + footprints.size() / 2, footprints.end());
    vc.footprint_px = footprints.empty() ? 1.0 : footprints[footprints.size() / 2];
    const int r = std::max(1, static_cast<int>(std::ceil(vc.footprint_px)));
    const cv::Mat disc = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1));
    cv::dilate(own, own, disc);
    cv::dilate(extra_marks, extra_marks, disc);
    const cv::Mat projection = own | extra_marks;
    const cv::Mat& mask = hv.mask;
    const cv::Mat missed = projection & ~mask;
    vc.mask_px = cv::countNonZero(mask);
    vc.others_hull_px = cv::countNonZero(projection);
    vc.covered_fraction = vc.mask_px > 0 ? cv::countNonZero(mask & projection) / vc.mask_px : 1.0;
    vc.missed_fraction = vc.others_hull_px > 0 ? cv::countNonZero(missed) / vc.others_hull_px : 0.0;
    // What view v alone carves beyond its outer outline: the others' hull beyond the hull of all
    // views (both drawn with the same voxel padding), outside the mask with its holes filled
    // (holes are judged across views, ResolveHoles), without one-pixel slivers.
    cv::Mat holes;
    std::vector<int> hole_areas;
    LabelHoles(mask, &holes, &hole_areas);
    const cv::Mat filled = mask | (holes > 0);
    cv::Mat thick;
    cv::erode(projection & ~own & ~filled, thick, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3)),
              cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    vc.carved_px = cv::countNonZero(thick);
    if (vc.carved_px > 0) {
      cv::Mat padded, distance;
      cv::copyMakeBorder(thick, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
      cv::distanceTransform(padded, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
      double max_distance = 0;
      cv::minMaxLoc(distance, nullptr, &max_distance);
      vc.carved_depth_px = max_distance + 1.0;  // the erosion above
    }
    vc.carved_fraction = vc.others_hull_px > 0 ? vc.carved_px / vc.others_hull_px : 0.0;
    if (vc.carved_px > 0) {
      const cv::Moments m = cv::moments(thick, true);
      vc.carved_centroid = Eigen::Vector2d(m.m10 / m.m00, m.m01 / m.m00);
    }
    carved.push_back(vc.carved_fraction);
    out.views.push_back(std::move(vc));
    out.others_hull.push_back(projection);
    out.own_hull.push_back(own);
    progress.Add();
  }
  progress.Done();
  std::vector<double> sorted = carved;
  std::sort(sorted.begin(), sorted.end());
  out.median_carved_fraction = sorted.empty() ? 0.0 : sorted[sorted.size() / 2];
  for (std::size_t v = 0; v < views; ++v) {
    ViewConsistency& vc = out.views[v];
    const double scale = std::sqrt(vc.mask_px / M_PI);
    const double depth_needed = std::max(options.suspect_depth * scale, 3.0 * vc.footprint_px);
    vc.suspect_depth_px = depth_needed;
    if (vc.carved_fraction >= options.suspect_fraction && vc.carved_depth_px >= depth_needed) {
      vc.suspect = true;
      std::ostringstream os;
      os.precision(3);
      os << "its mask misses " << 100.0 * vc.carved_fraction << " % of what every other view keeps (" << vc.carved_px
         << " px around pixel (" << std::lround(vc.carved_centroid.x()) << ", " << std::lround(vc.carved_centroid.y())
         << "), " << vc.carved_depth_px << " px deep; median over the views " << 100.0 * out.median_carved_fraction
         << " %)";
      vc.reason = os.str();
      out.suspects.push_back(v);
    }
  }
  out.time_ms = watch.ElapsedMs();
  std::ostringstream os;
  os << out.suspects.size() << " of " << views << " views suspect (carving >= " << 100.0 * options.suspect_fraction
     << " % of the others' hull, >= " << options.suspect_depth << " x the object's radius deep); "
     << out.nx << "x" << out.ny << "x" << out.nz << " voxels of " << box.step * 1000 << " mm";
  out.message = os.str();
  return out;
}

cv::Mat RepairedMask(const SilhouetteConsistency& consistency, std::size_t view, const cv::Mat& mask) {
  Require(view < consistency.views.size(), "repair: no such view");
  if (!consistency.views[view].suspect) return mask;
  const cv::Mat& projection = consistency.others_hull[view];
  Require(projection.size() == mask.size(), "repair: the mask's size differs from its view's");
  const cv::Mat binary = mask > 0;
  cv::Mat holes;
  std::vector<int> hole_areas;
  LabelHoles(binary, &holes, &hole_areas);
  const cv::Mat filled = binary | (holes > 0);
  const cv::Mat missed = projection & ~filled;
  // What only this view carves beyond its outline (as CheckSilhouetteConsistency measures it),
  // only its parts as deep as a suspect region: thin wedges along the outline are concavities
  // this view legitimately sees alone and stay carved. Those parts are widened by the voxel
  // padding (which the hull of all views draws around the mask) and kept where the mask misses
  // the others' hull.
  cv::Mat carved;
  cv::erode(projection & ~consistency.own_hull[view] & ~filled, carved,
            cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3)), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT,
            cv::Scalar(0));
  cv::Mat padded, distance, labels;
  cv::copyMakeBorder(carved, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::distanceTransform(padded, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  const int components = cv::connectedComponents(carved, labels, 8, CV_32S);
  std::vector<float> depth(static_cast<std::size_t>(components), 0.0f);
  for (int y = 0; y < carved.rows; ++y)
    for (int x = 0; x < carved.cols; ++x) {
      const int l = labels.at<int>(y, x);
      if (l > 0) depth[l] = std::max(depth[l], distance.at<float>(y + 1, x + 1) + 1.0f);  // + the erosion
    }
  cv::Mat thick(carved.size(), CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < carved.rows; ++y)
    for (int x = 0; x < carved.cols; ++x) {
      const int l = labels.at<int>(y, x);
      if (l > 0 && depth[l] >= consistency.views[view].suspect_depth_px) thick.at<std::uint8_t>(y, x) = 255;
    }
  const int r = static_cast<int>(std::ceil(consistency.views[view].footprint_px)) + 2;
  cv::dilate(thick, thick, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1)));
  cv::Mat out = binary | (thick & missed);
  return out;
}

HoleResolution ResolveHoles(const std::vector<Camera>& cameras, const std::vector<cv::Mat>& masks,
                            const Eigen::Vector3d& center, double radius, const VisualHullTestOptions& hull_options,
                            const ConsistencyOptions& options, int min_hole_px,
                            const std::vector<std::uint8_t>& examine) {
  std::string why;
  Require(options.Check(&why), "consistency options: ", why);
  Require(cameras.size() == masks.size(), "holes: cameras and masks differ in number");
  const Stopwatch watch;
  const std::size_t views = cameras.size();
  HoleResolution out;
  out.holes_kept.assign(views, 0);
  out.holes_filled.assign(views, 0);
  std::vector<cv::Mat> labels(views);
  std::vector<std::vector<int>> areas(views);
  std::vector<cv::Mat> filled(views);
  bool any = false;
  for (std::size_t v = 0; v < views; ++v) {
    const cv::Mat binary = masks[v] > 0;
    LabelHoles(binary, &labels[v], &areas[v]);
    // Small holes are not examined: label 0.
    std::vector<int> keep(areas[v].size() + 1, 0);
    for (std::size_t k = 0; k < areas[v].size(); ++k) keep[k + 1] = areas[v][k] >= min_hole_px ? static_cast<int>(k + 1) : 0;
    for (int y = 0; y < labels[v].rows; ++y) {
      int* l = labels[v].ptr<int>(y);
      for (int x = 0; x < labels[v].cols; ++x) l[x] = keep[l[x]];
    }
    filled[v] = binary.clone();
    filled[v].setTo(255, labels[v] > 0);
    any = any || cv::countNonZero(labels[v]) > 0;
  }
  out.masks.resize(views);
  for (std::size_t v = 0; v < views; ++v) out.masks[v] = masks[v] > 0;
  if (!any) {
    out.time_ms = watch.ElapsedMs();
    return out;
  }
  VisualHullTestOptions plain = hull_options;
  plain.support_plane.reset();
  const VisualHullTest hull(cameras, filled, plain);
  const CoarseCarve carve = CarveAroundHull(hull, center, radius, options.voxel_resolution);
  std::vector<Eigen::Vector3d> voxels;
  for (std::size_t i = 0; i < carve.box.size(); ++i)
    if (Kept(carve, i)) voxels.push_back(carve.box.Center(i));
  // Hole label of every hull voxel in every view (0: not in an examined hole).
  std::vector<std::vector<int>> label_of(views);
  for (std::size_t v = 0; v < views; ++v) {
    if (cv::countNonZero(labels[v]) == 0) continue;
    label_of[v].assign(voxels.size(), 0);
    for (std::size_t k = 0; k < voxels.size(); ++k) {
      const auto px = cameras[v].ProjectWorld(voxels[k]);
      if (!px) continue;
      const int x = static_cast<int>(std::lround(px->x())), y = static_cast<int>(std::lround(px->y()));
      if (x < 0 || y < 0 || x >= labels[v].cols || y >= labels[v].rows) continue;
      label_of[v][k] = labels[v].at<int>(y, x);
    }
  }
  for (std::size_t v = 0; v < views; ++v) {
    if (label_of[v].empty() || (!examine.empty() && !examine[v])) continue;
    const int holes = static_cast<int>(areas[v].size());
    std::vector<int> voxel_count(holes + 1, 0);
    std::vector<std::vector<int>> seen_through(holes + 1, std::vector<int>(views, 0));
    for (std::size_t k = 0; k < voxels.size(); ++k) {
      const int h = label_of[v][k];
      if (h == 0) continue;
      ++voxel_count[h];
      for (std::size_t w = 0; w < views; ++w)
        if (w != v && !label_of[w].empty() && label_of[w][k] > 0) ++seen_through[h][w];
    }
    std::vector<std::uint8_t> fill(holes + 1, 0);
    for (int h = 1; h <= holes; ++h) {
      if (areas[v][h - 1] < min_hole_px) continue;
      // A hole whose rays meet no hull voxel carves nothing: kept as it is.
      const int best = *std::max_element(seen_through[h].begin(), seen_through[h].end());
      const bool confirmed = voxel_count[h] == 0 || best >= options.hole_confirmation * voxel_count[h];
      if (confirmed) {
        ++out.holes_kept[v];
      } else {
        fill[h] = 1;
        ++out.holes_filled[v];
      }
    }
    for (int y = 0; y < labels[v].rows; ++y) {
      const int* l = labels[v].ptr<int>(y);
      std::uint8_t* m = out.masks[v].ptr<std::uint8_t>(y);
      for (int x = 0; x < labels[v].cols; ++x)
        if (fill[l[x]]) m[x] = 255;
    }
  }
  out.time_ms = watch.ElapsedMs();
  return out;
}

}  // namespace fvg
