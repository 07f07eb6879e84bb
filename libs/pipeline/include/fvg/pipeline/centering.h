#pragma once
// Detection and centring (stage 1, paper Section II): from an initial camera pose above the
// table with the optical axis vertical, blob analysis finds the object; a visual-servoing loop
// moves the camera parallel to the table until the optical axis passes through the blob
// centroid; a rough centre of the object is then triangulated from the centroids of a few
// images (the centring images plus probe views displaced by a known baseline).
//
// Control law (image-based visual servoing, one translation per iteration):
//   e = centroid - principal point (pixels)
//   camera translation in its own x/y = gain * Z * (e_x / fx, e_y / fy), z = 0
// Z, the depth of the blob, starts at the camera's height above the table (the only depth known
// before anything is seen) and is re-estimated after every move from the observed image motion
// (Z = f * |t| / |Δp| along the commanded direction), clamped to (0, height]. The camera keeps
// its orientation (optical axis vertical) and its height.
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "fvg/core/camera.h"
#include "fvg/core/json.h"
#include "fvg/silhouette/silhouette.h"

namespace fvg {

// Produces the image a camera sees (BGR or grey); in simulation a renderer, on a robot the
// camera after the arm has moved.
using ImageSource = std::function<cv::Mat(const Camera& camera)>;

struct CenteringOptions {
  double gain = 0.8;             // fraction of the estimated correction applied per iteration
  double tolerance_px = 0.5;     // converged when |centroid - principal point| <= this
  int max_iterations = 25;       // images taken by the servo loop (then kNotConverged)
  double min_blob_area_px = 30;  // a smaller blob (or none) means "not in view"
  // Blob analysis of each image: a fixed threshold suits the simulated scene (bright object on
  // a dark table); real images may need Otsu or a colour key.
  SilhouetteOptions silhouette = DefaultSilhouette();
  // Probe views for the rough centre: `probe_views` extra images with the camera displaced by
  // probe_baseline_fraction * height parallel to the table, around the centred pose.
  int probe_views = 4;
  double probe_baseline_fraction = 0.15;

  static SilhouetteOptions DefaultSilhouette() {
    SilhouetteOptions o = SilhouetteOptions::Classic(ThresholdMode::kFixed, 0.19 * 255.0, 0, 0);
    o.min_blob_area = 30.0;
    return o;
  }
  bool Check(std::string* why = nullptr) const;
};

enum class CenteringStatus {
  kConverged,     // optical axis through the blob centroid within tolerance
  kNotInView,     // no blob in the first image
  kLostObject,    // the blob disappeared during the loop
  kNotConverged,  // max_iterations reached
};
std::string ToString(CenteringStatus status);

struct CenteringIteration {
  int iteration = 0;
  Rigid3d cam_from_world;
  Eigen::Vector3d camera_center = Eigen::Vector3d::Zero();
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();   // blob centroid (pixels)
  Eigen::Vector2d error_px = Eigen::Vector2d::Zero();   // centroid - principal point
  double error_norm_px = 0.0;
  double blob_area_px = 0.0;
  bool touches_border = false;
  double depth_estimate = 0.0;                          // Z used for the next move (m)
  Eigen::Vector3d move_world = Eigen::Vector3d::Zero(); // camera translation commanded after it
};

struct CenteringResult {
  CenteringStatus status = CenteringStatus::kNotInView;
  std::string message;                    // one line: what happened and why
  std::vector<CenteringIteration> iterations;
  Camera final_camera;                    // the last pose (centred when converged)
  // Rough centre (triangulated centroid rays of the centring and probe images; falls back to
  // the final depth estimate along the optical axis) and a rough radius from the blob's extent.
  Eigen::Vector3d rough_center = Eigen::Vector3d::Zero();
  double rough_radius = 0.0;
  double triangulation_rms_m = 0.0;
  int views_for_center = 0;
  std::vector<Camera> probe_cameras;
  double time_ms = 0.0;

  bool Converged() const { return status == CenteringStatus::kConverged; }
  Json ToJson() const;
};

// A camera at `camera_center` looking straight down (optical axis -z world), image "up" = +y.
Camera DownLookingCamera(const CameraIntrinsics& intrinsics, const Eigen::Vector3d& camera_center);

// Runs detection and centring from `initial` (its optical axis must be vertical, pointing down;
// its centre above the table z = 0). Never throws for a missing or lost object: the status says
// so (see ThrowIfFailed). Throws fvg::Error on invalid options or an initial camera that does
// not look straight down.
CenteringResult CenterOnObject(const ImageSource& source, const Camera& initial,
                               const CenteringOptions& options = {});

// Throws fvg::Error with the result's message unless it converged.
void ThrowIfFailed(const CenteringResult& result);

}  // namespace fvg
