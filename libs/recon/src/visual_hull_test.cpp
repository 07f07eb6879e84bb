#include "fvg/recon/visual_hull_test.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>

#include "fvg/core/error.h"
#include "fvg/core/memory.h"
#include "fvg/core/progress.h"
#include "hull_internal.h"
#include "signed_field.h"

namespace fvg {

OutsideImagePolicy ParseOutsideImagePolicy(const std::string& text) {
  if (text == "inside") return OutsideImagePolicy::kInside;
  if (text == "outside") return OutsideImagePolicy::kOutside;
  if (text == "ignore" || text == "ignore-view") return OutsideImagePolicy::kIgnoreView;
  throw Error("unknown outside-image policy '" + text + "' (expected inside, outside or ignore)");
}

std::string ToString(OutsideImagePolicy policy) {
  switch (policy) {
    case OutsideImagePolicy::kInside: return "inside";
    case OutsideImagePolicy::kOutside: return "outside";
    case OutsideImagePolicy::kIgnoreView: return "ignore";
  }
  return "?";
}

SilhouetteBoundary ParseSilhouetteBoundary(const std::string& text) {
  if (text == "subpixel") return SilhouetteBoundary::kSubpixel;
  if (text == "pixel") return SilhouetteBoundary::kPixel;
  throw Error("--boundary: expected subpixel or pixel, got '" + text + "'");
}

std::string ToString(SilhouetteBoundary boundary) {
  return boundary == SilhouetteBoundary::kPixel ? "pixel" : "subpixel";
}

bool VisualHullTestOptions::Check(std::string* why) const {
  if (!(boundary_sigma_px >= 0.3 && boundary_sigma_px <= 5.0)) {
    if (why) *why = "boundary_sigma_px must be in [0.3, 5]";
    return false;
  }
  if (support_plane) {
    const Eigen::Vector4d& p = *support_plane;
    if (!p.allFinite() || std::abs(p.head<3>().norm() - 1.0) > 1e-9) {
      if (why) *why = "support_plane must be finite with a unit normal (n, d)";
      return false;
    }
  }
  if (bounding_ball && !(bounding_ball->center.allFinite() && bounding_ball->radius > 0 &&
                         std::isfinite(bounding_ball->radius))) {
    if (why) *why = "bounding_ball must have a finite centre and a positive finite radius";
    return false;
  }
  return true;
}

const HullView::BlurredPatch* HullView::OtherBlurredCellPatch(int x, int y) const {
  for (const BlurredPatch& p : blurred_patches)
    if (p.HoldsCell(x, y)) return &p;
  return nullptr;
}

namespace {

// Resamples a mask of a distorted camera into the ideal pinhole image with the same K.
cv::Mat UndistortMask(const cv::Mat& mask, const CameraIntrinsics& c, std::uint8_t outside_value) {
  cv::Mat K = (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
  cv::Mat D(1, static_cast<int>(c.distortion.size()), CV_64F);
  for (std::size_t i = 0; i < c.distortion.size(); ++i) D.at<double>(0, static_cast<int>(i)) = c.distortion[i];
  cv::Mat map_x, map_y;
  cv::initUndistortRectifyMap(K, D, cv::Mat(), K, mask.size(), CV_32FC1, map_x, map_y);
  cv::Mat out;
  cv::remap(mask, out, map_x, map_y, cv::INTER_NEAREST, cv::BORDER_CONSTANT, cv::Scalar(outside_value));
  return out;
}

// The reference construction (VisualHullTestOptions::dense_fields): every field over the whole
// padded image, with OpenCV's exact distance transforms.
void BuildFieldsDense(HullView& v, const cv::Mat& coverage, const cv::Mat& binary, std::uint8_t frame_value,
                      bool subpixel, double sigma) {
  cv::Mat padded;
  cv::copyMakeBorder(binary, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(frame_value));
  v.phi = recon_detail::ExactSignedDistanceField(padded);
  v.phi_stride = v.phi.cols;
  v.phi_q.resize(static_cast<std::size_t>(v.phi.rows) * v.phi.cols);
  for (int y = 0; y < v.phi.rows; ++y) {
    const float* ph = v.phi.ptr<float>(y);
    for (int x = 0; x < v.phi.cols; ++x) {
      const float q = std::clamp(std::round(ph[x] * 16.0f), -32752.0f, 32752.0f);
      v.phi_q[static_cast<std::size_t>(y) * v.phi.cols + x] = static_cast<std::int16_t>(q);
    }
  }
  v.phi_data = v.phi_q.data();
  if (subpixel) {
    cv::Mat unit, padded_coverage;
    cv::copyMakeBorder(coverage, padded_coverage, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(frame_value));
    padded_coverage.convertTo(unit, CV_32F, 1.0 / 255.0);
    cv::GaussianBlur(unit, v.blurred, cv::Size(0, 0), sigma, sigma,
                     cv::BORDER_REPLICATE);
    v.blurred_storage = {v.blurred};
    v.blurred_patches = {HullView::BlurredPatch{0, 0, v.blurred.cols, v.blurred.rows, v.blurred.ptr<float>(0),
                                                 static_cast<int>(v.blurred.step1())}};
    v.blurred_main = v.blurred_patches.front();
    // Margins: bilinear phi at q > m implies every corner's phi > m - sqrt(2) (phi is
    // 1-Lipschitz on centres at most sqrt(2) apart), so m = sqrt(2) + the largest phi of a
    // centre whose blurred class is "inside" while phi says outside (and vice versa).
    double worst_out = 0.0, worst_in = 0.0;
    // (on the fixed-point samples, whose neighbours differ by at most sqrt(2) + 1/16)
    for (int y = 0; y < padded.rows; ++y) {
      const std::int16_t* ph = v.phi_q.data() + static_cast<std::size_t>(y) * v.phi_stride;
      const float* bl = v.blurred.ptr<float>(y);
      for (int x = 0; x < padded.cols; ++x) {
        if (bl[x] >= 0.5f) worst_out = std::max(worst_out, ph[x] / 16.0);
        else worst_in = std::max(worst_in, -ph[x] / 16.0);
      }
    }
    v.margin_out = worst_out + 1.41421357 + 1.0 / 16.0 + 1e-6;
    v.margin_in = worst_in + 1.41421357 + 1.0 / 16.0 + 1e-6;
  }
  // Outline sets for polar tables (sphere compression). A point classified inside lies in the
  // pixel cell of a corner in S (kSubpixel: B >= 0.5 or phi < -margin_in at the centre; kPixel:
  // its nearest pixel, an object pixel), hence in the union of the unit squares of S dilated
  // by 3x3 (kPixel: of S); likewise for outside with T (B < 0.5 or phi > margin_out).
  cv::Mat in_set(binary.size(), CV_8UC1), out_set(binary.size(), CV_8UC1);
  for (int y = 0; y < binary.rows; ++y) {
    const std::uint8_t* mrow = binary.ptr<std::uint8_t>(y);
    std::uint8_t* irow = in_set.ptr<std::uint8_t>(y);
    std::uint8_t* orow = out_set.ptr<std::uint8_t>(y);
    for (int x = 0; x < binary.cols; ++x) {
      if (subpixel) {
        const double ph = v.phi_q[static_cast<std::size_t>(y + 1) * v.phi_stride + (x + 1)] / 16.0;
        const float bl = v.blurred.ptr<float>(y + 1)[x + 1];
        irow[x] = (bl >= 0.5f || ph < -v.margin_in) ? 255 : 0;
        orow[x] = (bl < 0.5f || ph > v.margin_out) ? 255 : 0;
      } else {
        irow[x] = mrow[x] ? 255 : 0;
        orow[x] = mrow[x] ? 0 : 255;
      }
    }
  }
  if (subpixel) {
    const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3));
    cv::dilate(in_set, in_set, kernel, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    cv::dilate(out_set, out_set, kernel, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  }
  // with_edge: pixels on the image edge count as outline (needed for the outermost extent,
  // whose farthest point along a direction may be where the set meets the image edge; the
  // innermost extent is only used inside the image shrunk by 2 px, where the first point of T'
  // from the image of the centre lies on an outline inside the image).
  auto collect_outline = [](const cv::Mat& set, bool with_edge, std::vector<float>* out) {
    for (int y = 0; y < set.rows; ++y) {
      const std::uint8_t* row = set.ptr<std::uint8_t>(y);
      const std::uint8_t* up = y > 0 ? set.ptr<std::uint8_t>(y - 1) : nullptr;
      const std::uint8_t* down = y + 1 < set.rows ? set.ptr<std::uint8_t>(y + 1) : nullptr;
      for (int x = 0; x < set.cols; ++x) {
        if (!row[x]) continue;
        const bool edge = !up || !down || x == 0 || x + 1 == set.cols;
        if ((with_edge && edge) || (up && !up[x]) || (down && !down[x]) || (x > 0 && !row[x - 1]) ||
            (x + 1 < set.cols && !row[x + 1])) {
          out->push_back(static_cast<float>(x));
          out->push_back(static_cast<float>(y));
        }
      }
    }
  };
  collect_outline(in_set, true, &v.boundary_px);
  collect_outline(out_set, false, &v.background_boundary_px);
  v.outside_set = out_set;
  v.outside_set_box = cv::Rect(0, 0, out_set.cols, out_set.rows);
  if (subpixel) {
    for (int y = 0; y < in_set.rows; ++y) {
      const std::uint8_t* row = in_set.ptr<std::uint8_t>(y);
      for (int x = 0; x < in_set.cols; ++x)
        if (row[x] && (y == 0 || y + 1 == in_set.rows || x == 0 || x + 1 == in_set.cols)) {
          v.edge_px.push_back(static_cast<float>(x));
          v.edge_px.push_back(static_cast<float>(y));
        }
    }
    // The classification is exactly "bilinear blurred >= 0.5" (the phi margins only shortcut
    // it). On any axis-aligned sub-rectangle of a cell a bilinear patch takes its extremes at
    // the corners, so a sub-cell whose corners are all >= 0.5 (all < 0.5) holds no boundary
    // point; the others are kept (with 1e-9 of slack for rounding).
    // Only cells between image pixels (padded 1 .. w): the tables certify nothing within
    // 2 px of the image edge, and a boundary point met there while walking out of the region
    // is covered by the S' pixels on the image edge (edge_px).
    for (int y = 1; y + 2 < v.blurred.rows; ++y)
      recon_detail::AppendContourCells(v.blurred, cv::Point(0, 0), y, 1, v.blurred.cols - 2, &v.contour_x,
                                       &v.contour_y);
  }
}

}  // namespace

VisualHullTest::VisualHullTest(std::vector<Camera> cameras, const std::vector<cv::Mat>& masks,
                               const VisualHullTestOptions& options)
    : impl_(std::make_unique<Impl>()) {
  RetainFreedMemory();  // the views' tables: some tens of MB per set-up (fvg/core/memory.h)
  std::string why;
  Require(options.Check(&why), "visual hull options: ", why);
  Require(!cameras.empty(), "visual hull: no views");
  Require(cameras.size() == masks.size(), "visual hull: " + std::to_string(cameras.size()) + " cameras but " +
                                              std::to_string(masks.size()) + " masks");
  impl_->options = options;
  impl_->subpixel = options.boundary == SilhouetteBoundary::kSubpixel;
  if (options.support_plane) {
    impl_->has_plane = true;
    impl_->plane_normal = options.support_plane->head<3>();
    impl_->plane_offset = (*options.support_plane)[3];
  }
  SetBoundingBall(options.bounding_ball);
  const bool frame_is_object = options.outside_image != OutsideImagePolicy::kOutside;
  const std::uint8_t frame_value = frame_is_object ? 255 : 0;
  impl_->views.resize(cameras.size());
  // Under a sanitizer's allocator the tables are allocations of their own, which it guards
  // (pieces of one arena would overrun into each other unseen).
  if (!options.dense_fields && !kSanitizerAllocator) {
    // Room for every view's fixed-point field, at most a blurred mask over the whole padded
    // image (the patches are less), the mask and the outside set, each rounded up to the
    // arena's alignment.
    std::size_t capacity = 0;
    for (const cv::Mat& m : masks) {
      const std::size_t padded = static_cast<std::size_t>(m.cols + 2) * (m.rows + 2);
      // + the mask and the outside set (bytes, at most the image)
      capacity += padded * (sizeof(std::int16_t) + sizeof(float) + 2) + 64 * TableArena::kAlignment;
    }
    impl_->arena = TableArena::Acquire(capacity);
    for (HullView& v : impl_->views) v.arena = impl_->arena.get();
  }
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    const Camera& cam = cameras[i];
    Require(cam.IsValid(&why), "visual hull: camera " + std::to_string(i) + ": ", why);
    const cv::Mat& in = masks[i];
    Require(!in.empty() && in.type() == CV_8UC1, "visual hull: mask " + std::to_string(i) + " must be CV_8UC1");
    Require(in.cols == cam.intrinsics.width && in.rows == cam.intrinsics.height,
            "visual hull: mask " + std::to_string(i) + " is " + std::to_string(in.cols) + "x" +
                std::to_string(in.rows) + " but its camera is " + std::to_string(cam.intrinsics.width) + "x" +
                std::to_string(cam.intrinsics.height));
  }
  // Large masks (1600 x 1200 on DTU) take a while per view; the views are independent.
  Progress progress("visual hull: per-view tables", cameras.size(), true, "views");
  progress.SetFirstLineAfter(1.0);
  const bool subpixel = impl_->subpixel;
  tbb::parallel_for(std::size_t{0}, cameras.size(), [&](std::size_t i) {
    const Camera& cam = cameras[i];
    const cv::Mat& in = masks[i];
    HullView& v = impl_->views[i];
    v.camera = cam;
    v.width = in.cols;
    v.height = in.rows;
    cv::Mat coverage = in;  // read only
    if (!options.mask_is_coverage) {
      coverage = v.ArenaMat(in.size(), CV_8UC1);
      cv::compare(in, 0, coverage, cv::CMP_GT);  // in place: same size and type
    }
    if (cam.intrinsics.HasDistortion()) coverage = UndistortMask(coverage, cam.intrinsics, frame_value);
    // A binary mask's coverage is already 0/255 (its object: >= 128).
    const cv::Mat binary = options.mask_is_coverage ? cv::Mat(coverage >= 128) : coverage;
    v.mask = binary;
    const Eigen::Matrix3d K = cam.intrinsics.K();
    v.M = K * cam.cam_from_world.RotationMatrix();
    v.m = K * cam.cam_from_world.translation;
    v.frame_value = frame_value;
    if (options.dense_fields)
      BuildFieldsDense(v, coverage, binary, frame_value, subpixel, options.boundary_sigma_px);
    else
      recon_detail::BuildFieldsBanded(v, coverage, binary, frame_value, subpixel, options.boundary_sigma_px);
  });
  progress.Step(cameras.size());
  progress.Done();
}

VisualHullTest::~VisualHullTest() = default;

std::size_t VisualHullTest::NumViews() const { return impl_->views.size(); }
const Camera& VisualHullTest::camera(std::size_t view) const { return impl_->views.at(view).camera; }
const VisualHullTestOptions& VisualHullTest::options() const { return impl_->options; }

bool VisualHullTest::AboveSupportPlane(const Eigen::Vector3d& point_world) const {
  return impl_->AbovePlane(point_world);
}

bool VisualHullTest::WithinBounds(const Eigen::Vector3d& point_world) const {
  return impl_->WithinBounds(point_world);
}

void VisualHullTest::SetBoundingBall(const std::optional<VisualHullTestOptions::Ball>& ball) {
  VisualHullTestOptions o = impl_->options;
  o.bounding_ball = ball;
  std::string why;
  Require(o.Check(&why), "visual hull options: ", why);
  impl_->options.bounding_ball = ball;
  impl_->has_ball = ball.has_value();
  impl_->ball_center = ball ? ball->center : Eigen::Vector3d::Zero();
  impl_->ball_radius = ball ? ball->radius : 0.0;
}

bool VisualHullTest::Contains(const Eigen::Vector3d& point_world, std::uint64_t* projections) const {
  return impl_->ContainsFrom(point_world, nullptr, projections);
}

void VisualHullTest::ContainsBatch(const std::vector<Eigen::Vector3d>& points, std::vector<std::uint8_t>* inside,
                                   std::uint64_t* projections) const {
  inside->resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) (*inside)[i] = Contains(points[i], projections) ? 1 : 0;
}

int VisualHullTest::CountViewsContaining(const Eigen::Vector3d& point_world) const {
  int count = 0;
  for (const HullView& v : impl_->views)
    if (impl_->CountsAsInside(impl_->Classify(v, v.M * point_world + v.m, nullptr))) ++count;
  return count;
}

ViewTest VisualHullTest::TestView(std::size_t view, const Eigen::Vector3d& point_world, double* phi) const {
  const HullView& v = impl_->views.at(view);
  double value = 0.0;
  const ViewTest t = impl_->Classify(v, v.M * point_world + v.m, &value);
  if (phi) *phi = (t == ViewTest::kInside || t == ViewTest::kOutside) ? value : 0.0;
  return t;
}

bool VisualHullTest::CountsAsInside(ViewTest result) const { return impl_->CountsAsInside(result); }

double VisualHullTest::SignedDistancePx(std::size_t view, const Eigen::Vector2d& pixel) const {
  const HullView& v = impl_->views.at(view);
  double value = 0.0;
  const ViewTest t = impl_->Classify(v, Eigen::Vector3d(pixel.x(), pixel.y(), 1.0), &value);
  if (t == ViewTest::kOutsideImage) return impl_->options.outside_image == OutsideImagePolicy::kOutside ? 1.0 : -1.0;
  return value;
}

const cv::Mat& VisualHullTest::SignedDistanceField(std::size_t view) const {
  HullView& v = impl_->views.at(view);
  // The hot path keeps the fixed-point field (exact near the silhouette, see signed_field.h);
  // the float field is the exact one everywhere, built on first use.
  const std::lock_guard<std::mutex> lock(impl_->float_field_mutex);
  if (v.phi.empty()) {
    cv::Mat padded;
    cv::copyMakeBorder(v.mask, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(v.frame_value));
    v.phi = recon_detail::ExactSignedDistanceField(padded);
  }
  return v.phi;
}
const cv::Mat& VisualHullTest::Mask(std::size_t view) const { return impl_->views.at(view).mask; }
const Eigen::Matrix3d& VisualHullTest::ProjectionRotation(std::size_t view) const { return impl_->views.at(view).M; }
const Eigen::Vector3d& VisualHullTest::ProjectionOffset(std::size_t view) const { return impl_->views.at(view).m; }

double VisualHullTest::SafeStep(std::size_t view, const Eigen::Vector3d& point_world,
                                const Eigen::Vector3d& direction) const {
  const HullView& v = impl_->views.at(view);
  const Eigen::Vector3d h0 = v.M * point_world + v.m;
  double phi = 0.0;
  if (impl_->Classify(v, h0, &phi) != ViewTest::kOutside) return 0.0;
  return Impl::SafeStepFromImageDistance(h0, v.M * direction, impl_->SafeImageDistance(v, phi));
}

double VisualHullTest::SupportPlaneSafeStep(const Eigen::Vector3d& point_world,
                                            const Eigen::Vector3d& direction) const {
  if (impl_->AbovePlane(point_world)) return 0.0;
  const double height = impl_->plane_normal.dot(point_world) + impl_->plane_offset;  // < 0
  const double rise = impl_->plane_normal.dot(direction);
  if (!(rise > 0.0)) return std::numeric_limits<double>::infinity();
  // Strictly below up to (not including) the crossing.
  return -height / rise * (1.0 - 1e-12);
}

double VisualHullTest::BoundingBallSafeStep(const Eigen::Vector3d& point_world,
                                            const Eigen::Vector3d& direction) const {
  if (impl_->InBall(point_world)) return 0.0;
  const Eigen::Vector3d w = point_world - impl_->ball_center;
  const double b = w.dot(direction);
  const double c = w.squaredNorm() - impl_->ball_radius * impl_->ball_radius;  // > 0 outside
  const double disc = b * b - c;
  if (!(b < 0.0) || !(disc > 0.0)) return std::numeric_limits<double>::infinity();  // moves away or misses
  // Strictly outside up to (not including) the entry point.
  return (-b - std::sqrt(disc)) * (1.0 - 1e-12);
}

double VisualHullTest::SafeStepAll(const Eigen::Vector3d& point_world, const Eigen::Vector3d& direction,
                                   std::uint64_t* projections) const {
  double best = std::max(SupportPlaneSafeStep(point_world, direction), BoundingBallSafeStep(point_world, direction));
  for (std::size_t i = 0; i < impl_->views.size(); ++i) best = std::max(best, SafeStep(i, point_world, direction));
  if (projections) *projections += impl_->views.size();
  return best;
}

double VisualHullTest::PixelsPerMetre(const Eigen::Vector3d& point_world, const Eigen::Vector3d& direction) const {
  double best = 0.0;
  for (const HullView& v : impl_->views) {
    const Eigen::Vector3d h0 = v.M * point_world + v.m;
    if (!(h0.z() > 1e-12)) continue;
    best = std::max(best, Impl::ImageSpeed(h0, v.M * direction));
  }
  return best;
}

}  // namespace fvg
