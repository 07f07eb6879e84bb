#pragma once
// Noise models of synthetic acquisition: robot pose error and silhouette errors
// (image noise is RenderOptions::noise_sigma).
#include <cstdint>
#include <opencv2/core.hpp>
#include <random>
#include <string>

#include "fvg/core/rigid3.h"

namespace fvg {

// The pose written to a dataset (cam_from_world) differs from the true one. With
// world_from_cam = (R, C) (rotation, camera centre):
//   per view:  R_given = R_true * Exp(theta * a),  C_given = C_true + t * d
//              with a, d independent random unit vectors, theta = rotation_deg, t = translation_m,
//              so the rotation angle between true and given is exactly theta and the centres are
//              exactly t apart;
//   hand-eye:  a fixed camera-frame offset E = (Exp(theta_he * a_he), t_he * d_he) drawn once per
//              dataset, world_from_cam_given = world_from_cam_true * E (same for every view).
// Both may be combined (hand-eye first, then the per-view error).
struct PoseErrorOptions {
  double rotation_deg = 0.0;
  double translation_m = 0.0;
  double hand_eye_rotation_deg = 0.0;
  double hand_eye_translation_m = 0.0;

  bool Check(std::string* why = nullptr) const;
  bool Any() const {
    return rotation_deg != 0 || translation_m != 0 || hand_eye_rotation_deg != 0 ||
           hand_eye_translation_m != 0;
  }
};

// Draws the hand-eye offset once (camera frame; identity when the options have none).
Rigid3d DrawHandEyeOffset(const PoseErrorOptions& options, std::mt19937_64* rng);
// Given pose from the true one (see PoseErrorOptions). `hand_eye` is DrawHandEyeOffset's result.
Rigid3d PerturbPose(const Rigid3d& cam_from_world_true, const PoseErrorOptions& options,
                    const Rigid3d& hand_eye, std::mt19937_64* rng);
// Uniform random unit vector.
Eigen::Vector3d RandomUnitVector(std::mt19937_64* rng);

// Silhouette errors applied to a written mask (the exact one is kept as ground truth).
struct SilhouetteErrorOptions {
  int grow_px = 0;                    // > 0 dilates, < 0 erodes by |grow_px| pixels (disc)
  double boundary_flip_probability = 0.0;  // each pixel on the mask boundary (both sides)
                                           // flips with this probability
  int spurious_blobs = 0;             // random false-positive discs on the background
  double spurious_blob_radius_px = 4.0;

  bool Check(std::string* why = nullptr) const;
  bool Any() const {
    return grow_px != 0 || boundary_flip_probability > 0 || spurious_blobs > 0;
  }
};

// Returns a corrupted copy of `mask` (CV_8UC1 0/255), deterministic given `seed`.
cv::Mat ApplySilhouetteErrors(const cv::Mat& mask, const SilhouetteErrorOptions& options,
                              std::uint64_t seed);

}  // namespace fvg
