#include "fvg/calib/tracks.h"

#include <Eigen/Dense>
#include <algorithm>
#include <numbers>
#include <cstdint>
#include <cmath>
#include <map>
#include <cstdlib>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "fvg/core/progress.h"
#include "fvg/core/error.h"
#include "parallel.h"

namespace fvg {
namespace {

class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  std::size_t Find(std::size_t x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];  // path halving
      x = parent_[x];
    }
    return x;
  }
  void Union(std::size_t a, std::size_t b) {
    a = Find(a);
    b = Find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<std::size_t> parent_;
};

}  // namespace

std::vector<Track> BuildTracks(const std::vector<ViewFeatures>& features,
                               const std::vector<PairMatches>& matches, int min_views,
                               TrackBuildStats* stats) {
  const std::size_t num_views = features.size();
  std::vector<std::size_t> offset(num_views + 1, 0);
  for (std::size_t i = 0; i < num_views; ++i) offset[i + 1] = offset[i] + features[i].size();
  const std::size_t num_nodes = offset.back();
  UnionFind sets(num_nodes);
  std::vector<bool> matched(num_nodes, false);
  // The views of each set (valid at its root), as bit words.
  const std::size_t words = (num_views + 63) / 64;
  std::vector<std::uint64_t> views(num_nodes * words, 0);
  for (std::size_t v = 0; v < num_views; ++v) {
    for (std::size_t n = offset[v]; n < offset[v + 1]; ++n) views[n * words + v / 64] = std::uint64_t{1} << (v % 64);
  }
  std::vector<std::size_t> order(matches.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t x, std::size_t y) { return matches[x].matches.size() > matches[y].matches.size(); });
  TrackBuildStats local;
  for (const std::size_t p : order) {
    const PairMatches& pair = matches[p];
    Require(pair.view_a >= 0 && pair.view_b >= 0 &&
                pair.view_a < static_cast<int>(num_views) &&
                pair.view_b < static_cast<int>(num_views),
            "tracks: a match names a view that does not exist");
    for (const auto& [ia, ib] : pair.matches) {
      Require(ia >= 0 && ib >= 0 && ia < static_cast<int>(features[pair.view_a].size()) &&
                  ib < static_cast<int>(features[pair.view_b].size()),
              "tracks: a match names a keypoint that does not exist");
      const std::size_t ra = sets.Find(offset[pair.view_a] + ia);
      const std::size_t rb = sets.Find(offset[pair.view_b] + ib);
      if (ra == rb) continue;
      bool conflict = false;
      for (std::size_t w = 0; w < words && !conflict; ++w) conflict = (views[ra * words + w] & views[rb * words + w]) != 0;
      if (conflict) {
        ++local.conflicting;
        continue;
      }
      sets.Union(ra, rb);
      const std::size_t root = sets.Find(ra);
      for (std::size_t w = 0; w < words; ++w) views[root * words + w] = views[ra * words + w] | views[rb * words + w];
      matched[offset[pair.view_a] + ia] = matched[offset[pair.view_b] + ib] = true;
    }
  }

  std::map<std::size_t, Track> components;
  for (std::size_t view = 0; view < num_views; ++view) {
    for (std::size_t k = 0; k < features[view].size(); ++k) {
      const std::size_t node = offset[view] + k;
      if (!matched[node]) continue;
      components[sets.Find(node)].observations.push_back(
          {static_cast<int>(view), static_cast<int>(k), features[view].keypoints[k]});
    }
  }

  std::vector<Track> tracks;
  for (auto& [root, track] : components) {
    ++local.components;
    if (static_cast<int>(track.observations.size()) < min_views) {
      ++local.too_short;
      continue;
    }
    tracks.push_back(std::move(track));
  }
  local.kept = static_cast<int>(tracks.size());
  if (stats) *stats = local;
  return tracks;
}

bool KeypointRefinementOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(size_factor > 0)) return fail("keypoint refinement: size_factor must be > 0");
  if (min_half_size_px < 2 || max_half_size_px < min_half_size_px)
    return fail("keypoint refinement: need 2 <= min_half_size_px <= max_half_size_px");
  if (!(max_shift_px > 0)) return fail("keypoint refinement: max_shift_px must be > 0");
  if (!(min_correlation > 0 && min_correlation < 1)) return fail("keypoint refinement: min_correlation must be in (0, 1)");
  if (max_iterations < 1 || max_iterations > 10000) return fail("keypoint refinement: max_iterations must be in 1..10000");
  return true;
}

KeypointRefinementStats RefineTrackKeypoints(const std::vector<cv::Mat>& images,
                                             const std::vector<ViewFeatures>& features,
                                             const KeypointRefinementOptions& options,
                                             std::vector<Track>* tracks, int num_threads,
                                             Progress* progress) {
  std::string why;
  Require(options.Check(&why), why);
  Require(images.size() == features.size(), "keypoint refinement: one feature set per image is required");
  KeypointRefinementStats stats;
  if (!options.enabled) return stats;
  for (std::size_t i = 0; i < images.size(); ++i) {
    Require(!images[i].empty(), "keypoint refinement: view " + std::to_string(i) + " has no image");
  }
  // Float grey images of the views that the tracks observe, once.
  std::vector<bool> used(images.size(), false);
  for (const Track& track : *tracks) {
    for (const TrackObservation& o : track.observations) {
      Require(o.view >= 0 && o.view < static_cast<int>(images.size()),
              "keypoint refinement: a track observes view " + std::to_string(o.view) + ", which has no image");
      used[o.view] = true;
    }
  }
  std::vector<cv::Mat> grey(images.size());
  calib_internal::ParallelFor(images.size(), num_threads, [&](std::size_t i) {
    if (!used[i]) return;
    cv::Mat g;
    if (images[i].channels() == 3) cv::cvtColor(images[i], g, cv::COLOR_BGR2GRAY);
    else if (images[i].channels() == 4) cv::cvtColor(images[i], g, cv::COLOR_BGRA2GRAY);
    else g = images[i];
    g.convertTo(grey[i], CV_32F);
  });
  auto size_of = [&](const TrackObservation& o) {
    const auto& f = features[o.view];
    return (o.feature >= 0 && o.feature < static_cast<int>(f.sizes.size())) ? f.sizes[o.feature] : 0.0f;
  };
  auto angle_of = [&](const TrackObservation& o) {
    const auto& f = features[o.view];
    return (o.feature >= 0 && o.feature < static_cast<int>(f.angles.size())) ? f.angles[o.feature] : 0.0f;
  };
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, options.max_iterations, 1e-5);
  struct Counts {
    int observations = 0, refined = 0, rejected = 0;
    double shift_sum = 0.0;
  };
  std::vector<Counts> per_track(tracks->size());
  calib_internal::ParallelFor(tracks->size(), num_threads, [&](std::size_t t) {
    Track& track = (*tracks)[t];
    Counts& counts = per_track[t];
    if (progress) progress->Add();
    if (track.observations.size() < 2) return;
    std::size_t ref = 0;
    for (std::size_t k = 1; k < track.observations.size(); ++k) {
      if (size_of(track.observations[k]) > size_of(track.observations[ref])) ref = k;
    }
    const TrackObservation& r = track.observations[ref];
    if (r.feature < 0 || size_of(r) <= 0) return;
    const int h = std::clamp(static_cast<int>(std::lround(options.size_factor * size_of(r))),
                             options.min_half_size_px, options.max_half_size_px);
    const cv::Mat& image_r = grey[r.view];
    if (r.pixel.x() < h + 1 || r.pixel.y() < h + 1 || r.pixel.x() > image_r.cols - h - 2 ||
        r.pixel.y() > image_r.rows - h - 2) {
      return;
    }
    cv::Mat templ;
    cv::getRectSubPix(image_r, cv::Size(2 * h + 1, 2 * h + 1), cv::Point2f(r.pixel.x(), r.pixel.y()), templ, CV_32F);
    for (std::size_t k = 0; k < track.observations.size(); ++k) {
      if (k == ref) continue;
      TrackObservation& o = track.observations[k];
      if (o.feature < 0 || size_of(o) <= 0) continue;
      ++counts.observations;
      const double scale = size_of(o) / size_of(r);
      const int margin = static_cast<int>(std::ceil(h * std::max(1.0, scale) * 1.5)) + 3;
      const cv::Mat& image_o = grey[o.view];
      if (o.pixel.x() < margin + 1 || o.pixel.y() < margin + 1 || o.pixel.x() > image_o.cols - margin - 2 ||
          o.pixel.y() > image_o.rows - margin - 2) {
        ++counts.rejected;
        continue;
      }
      cv::Mat input;
      cv::getRectSubPix(image_o, cv::Size(2 * margin + 1, 2 * margin + 1), cv::Point2f(o.pixel.x(), o.pixel.y()),
                        input, CV_32F);
      // Initial warp (template -> input coordinates): the similarity of the two keypoints.
      // OpenCV's keypoint angles (SIFT and ORB) turn with the image's y axis pointing down, so
      // the rotation from the reference to this view is angle_o - angle_r in pixel
      // coordinates; the opposite sign is tried only when that start fails (mirrored texture).
      double best_correlation = -1.0;
      cv::Mat best_warp;
      for (const double sign : {1.0, -1.0}) {
        const double delta = sign * (angle_of(o) - angle_of(r)) * std::numbers::pi / 180.0;
        cv::Mat warp = cv::Mat::zeros(2, 3, CV_32F);
        const double c = scale * std::cos(delta), s = scale * std::sin(delta);
        warp.at<float>(0, 0) = static_cast<float>(c);
        warp.at<float>(0, 1) = static_cast<float>(-s);
        warp.at<float>(1, 0) = static_cast<float>(s);
        warp.at<float>(1, 1) = static_cast<float>(c);
        warp.at<float>(0, 2) = static_cast<float>(margin - (c * h - s * h));
        warp.at<float>(1, 2) = static_cast<float>(margin - (s * h + c * h));
        try {
          const double correlation =
              cv::findTransformECC(templ, input, warp, cv::MOTION_AFFINE, criteria, cv::noArray(), 1);
          if (correlation > best_correlation) {
            best_correlation = correlation;
            best_warp = warp.clone();
          }
        } catch (const cv::Exception&) {
          // Did not converge from this start.
        }
        if (best_correlation >= options.min_correlation) break;
        if (std::abs(angle_of(o) - angle_of(r)) < 1e-3f) break;  // both starts are the same
      }
      if (best_warp.empty() || best_correlation < options.min_correlation) {
        ++counts.rejected;
        continue;
      }
      const double u = best_warp.at<float>(0, 0) * h + best_warp.at<float>(0, 1) * h + best_warp.at<float>(0, 2);
      const double v = best_warp.at<float>(1, 0) * h + best_warp.at<float>(1, 1) * h + best_warp.at<float>(1, 2);
      const Eigen::Vector2d refined(o.pixel.x() - margin + u, o.pixel.y() - margin + v);
      const double shift = (refined - o.pixel).norm();
      if (!refined.allFinite() || shift > options.max_shift_px) {
        ++counts.rejected;
        continue;
      }
      o.pixel = refined;
      ++counts.refined;
      counts.shift_sum += shift;
    }
  });
  double shift_sum = 0.0;
  for (const Counts& c : per_track) {
    stats.observations += c.observations;
    stats.refined += c.refined;
    stats.rejected += c.rejected;
    shift_sum += c.shift_sum;
  }
  if (stats.refined > 0) stats.mean_shift_px = shift_sum / stats.refined;
  return stats;
}

void LabelTracksWithMasks(const std::vector<cv::Mat>& masks, double margin_px,
                          std::vector<Track>* tracks) {
  // Distance of every background pixel to the object, per view with a mask.
  std::vector<cv::Mat> distance(masks.size());
  for (std::size_t i = 0; i < masks.size(); ++i) {
    if (masks[i].empty()) continue;
    cv::Mat background = masks[i] == 0;  // 255 where not object
    cv::distanceTransform(background, distance[i], cv::DIST_L2, 3);
  }
  for (Track& track : *tracks) {
    int inside = 0, far_outside = 0, seen = 0;
    for (const TrackObservation& obs : track.observations) {
      if (obs.view < 0 || obs.view >= static_cast<int>(masks.size()) || distance[obs.view].empty()) continue;
      const cv::Mat& d = distance[obs.view];
      const int u = static_cast<int>(std::lround(obs.pixel.x()));
      const int v = static_cast<int>(std::lround(obs.pixel.y()));
      if (u < 0 || v < 0 || u >= d.cols || v >= d.rows) continue;
      ++seen;
      const float dist = d.at<float>(v, u);
      if (dist == 0.0f) {
        ++inside;
      } else if (dist > margin_px) {
        ++far_outside;
      }
    }
    if (seen == 0) {
      track.label = TrackLabel::kUnknown;
    } else if (far_outside == seen) {
      track.label = TrackLabel::kBackground;
    } else if (2 * inside > seen) {
      track.label = TrackLabel::kObject;
    } else {
      track.label = TrackLabel::kUnknown;
    }
  }
}

std::optional<TriangulatedPoint> TriangulateTrack(const Track& track, const std::vector<Camera>& cameras,
                                                  const TriangulationOptions& options) {
  const std::size_t m = track.observations.size();
  if (m < 2) return std::nullopt;
  std::vector<Eigen::Vector2d> normalized(m);
  std::vector<const Camera*> cams(m);
  for (std::size_t k = 0; k < m; ++k) {
    const TrackObservation& obs = track.observations[k];
    Require(obs.view >= 0 && obs.view < static_cast<int>(cameras.size()),
            "triangulation: observation of view " + std::to_string(obs.view) + " which does not exist");
    cams[k] = &cameras[obs.view];
    normalized[k] = cams[k]->intrinsics.NormalizedFromImage(obs.pixel);
  }

  // Widest angle between the viewing rays.
  std::vector<Eigen::Vector3d> directions(m);
  for (std::size_t k = 0; k < m; ++k) {
    directions[k] = cams[k]->cam_from_world.rotation.conjugate() *
                    Eigen::Vector3d(normalized[k].x(), normalized[k].y(), 1.0).normalized();
  }
  double max_angle = 0.0;
  for (std::size_t a = 0; a < m; ++a) {
    for (std::size_t b = a + 1; b < m; ++b) {
      max_angle = std::max(max_angle, std::acos(std::clamp(directions[a].dot(directions[b]), -1.0, 1.0)));
    }
  }
  if (max_angle * 180.0 / std::numbers::pi < options.min_triangulation_angle_deg) return std::nullopt;

  // DLT: each view gives x * P3 - P1 = 0 and y * P3 - P2 = 0 (normalised P = [R | t]).
  Eigen::MatrixXd A(2 * m, 4);
  for (std::size_t k = 0; k < m; ++k) {
    const Eigen::Matrix<double, 3, 4> P = cams[k]->cam_from_world.Matrix3x4();
    A.row(2 * k) = normalized[k].x() * P.row(2) - P.row(0);
    A.row(2 * k + 1) = normalized[k].y() * P.row(2) - P.row(1);
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  const Eigen::Vector4d h = svd.matrixV().col(3);
  if (std::abs(h[3]) < 1e-12) return std::nullopt;
  Eigen::Vector3d x = h.head<3>() / h[3];

  // Gauss-Newton on the normalised-plane reprojection error (scaled by the focal length).
  auto residuals = [&](const Eigen::Vector3d& point, Eigen::VectorXd* r, Eigen::MatrixXd* J) {
    r->resize(2 * m);
    if (J) J->resize(2 * m, 3);
    for (std::size_t k = 0; k < m; ++k) {
      const Eigen::Matrix3d R = cams[k]->cam_from_world.RotationMatrix();
      const Eigen::Vector3d p = R * point + cams[k]->cam_from_world.translation;
      const double fx = cams[k]->intrinsics.fx, fy = cams[k]->intrinsics.fy;
      (*r)[2 * k] = fx * (p.x() / p.z() - normalized[k].x());
      (*r)[2 * k + 1] = fy * (p.y() / p.z() - normalized[k].y());
      if (J) {
        Eigen::Matrix<double, 2, 3> dproj;
        dproj << 1.0 / p.z(), 0, -p.x() / (p.z() * p.z()), 0, 1.0 / p.z(), -p.y() / (p.z() * p.z());
        dproj.row(0) *= fx;
        dproj.row(1) *= fy;
        J->block<2, 3>(2 * k, 0) = dproj * R;
      }
    }
  };
  auto all_in_front = [&](const Eigen::Vector3d& point) {
    for (std::size_t k = 0; k < m; ++k) {
      if (!(cams[k]->Depth(point) > 1e-6)) return false;
    }
    return true;
  };
  if (!x.allFinite() || !all_in_front(x)) return std::nullopt;
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  for (int it = 0; it < options.gauss_newton_iterations; ++it) {
    residuals(x, &r, &J);
    const Eigen::Vector3d step = (J.transpose() * J).ldlt().solve(-J.transpose() * r);
    if (!step.allFinite()) break;
    const Eigen::Vector3d candidate = x + step;
    if (!all_in_front(candidate)) break;
    Eigen::VectorXd r_new;
    residuals(candidate, &r_new, nullptr);
    if (r_new.squaredNorm() > r.squaredNorm()) break;
    x = candidate;
    if (step.norm() < 1e-10) break;
  }
  residuals(x, &r, nullptr);
  double max_error = 0.0;
  for (std::size_t k = 0; k < m; ++k) max_error = std::max(max_error, r.segment<2>(2 * k).norm());
  if (max_error > options.max_reprojection_error_px) return std::nullopt;

  TriangulatedPoint out;
  out.point = x;
  out.max_angle_deg = max_angle * 180.0 / std::numbers::pi;
  out.rms_error_px = std::sqrt(r.squaredNorm() / static_cast<double>(m));
  return out;
}

}  // namespace fvg
