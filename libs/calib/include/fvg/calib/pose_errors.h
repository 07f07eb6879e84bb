#pragma once
// Errors of estimated camera poses against the truth, absolute and relative. Images cannot see
// a transform shared by every camera (it moves the whole scene), so the relative error is
// measured after the best rigid (and, separately, similarity) alignment of the estimated
// cameras to the true ones; the alignment itself is the shared offset, reported split into
// the parts the table plane can fix (tilt, height) and those it cannot (yaw, x/y, scale).
#include <Eigen/Core>
#include <vector>

#include "fvg/core/json.h"
#include "fvg/core/rigid3.h"

namespace fvg {

struct PoseErrorStats {
  double rotation_mean_deg = 0.0;
  double rotation_rms_deg = 0.0;
  double rotation_max_deg = 0.0;
  double center_mean_m = 0.0;  // distance between camera centres
  double center_rms_m = 0.0;
  double center_max_m = 0.0;
  std::vector<double> per_view_rotation_deg;  // one per view (which views are bad)
  std::vector<double> per_view_center_m;
  Json ToJson() const;
};

// A world transform true_from_estimated: x_true = scale * rotation * x_est + translation.
struct SharedOffset {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  double scale = 1.0;
  // Its parts: tilt = angle between rotation * z and z; yaw = remaining rotation about z;
  // height = translation z; horizontal = |translation xy| (displacement of the world origin,
  // which lies on the table under the object in rendered datasets).
  double tilt_deg() const;
  double yaw_deg() const;
  double height_m() const { return translation.z(); }
  double horizontal_m() const { return translation.head<2>().norm(); }
  Json ToJson() const;
};

struct PoseComparison {
  PoseErrorStats absolute;            // estimated vs true as they are
  PoseErrorStats relative_rigid;      // after the best rigid alignment
  PoseErrorStats relative_similarity; // after the best similarity alignment
  SharedOffset rigid_offset;          // the alignment found (true_from_estimated)
  SharedOffset similarity_offset;
  Json ToJson() const;
};

// Aligns with Umeyama's method on four points per camera: the centre and the centre plus
// `frame_size_m` along each camera axis, so that orientations weigh in as well as positions.
PoseComparison ComparePoses(const std::vector<Rigid3d>& estimated_cam_from_world,
                            const std::vector<Rigid3d>& true_cam_from_world,
                            double frame_size_m = 0.1);

// Applies a shared offset to poses: cameras re-expressed in the "true" frame of the offset.
std::vector<Rigid3d> ApplySharedOffset(const std::vector<Rigid3d>& cam_from_world,
                                       const SharedOffset& true_from_estimated);

}  // namespace fvg
