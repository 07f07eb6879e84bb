#pragma once
// Camera pose refinement (stage 4): features tracked across the views, triangulated with
// the given poses, then a robust bundle adjustment with a prior per pose and the known table
// plane (z = 0) as the gauge anchor for height and tilt. When the given poses are already
// consistent with the images, or there are too few features, the input poses are kept and the
// summary says why: refinement never makes things worse by design of the acceptance test.
//
// Each view's pose comes with its uncertainty (posterior covariance from the reduced camera
// system) and how much of its prior variance the images leave; a pose the images do not
// determine is held at its given value and reported as not observable.
//
// Stages (each usable on its own):
//   DetectViewFeatures / SelectViewPairs / MatchViewPairs / BuildTracks   (features.h, tracks.h)
//   RefineTrackKeypoints                  (tracks.h: affine re-location, images only)
//   RefinePosesFromTracks                 (this file: triangulation, table, BA rounds, uncertainty)
//   RefinePoses                           (images + masks -> tracks -> the above)
//   RefineDatasetPoses                    (a dataset folder; checks its files)
#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "fvg/calib/bundle_adjustment.h"
#include "fvg/calib/features.h"
#include "fvg/calib/pose_errors.h"
#include "fvg/calib/tracks.h"
#include "fvg/core/camera.h"
#include "fvg/core/json.h"
#include "fvg/io/dataset.h"

namespace fvg {

struct PoseRefinementOptions {
  FeatureOptions features;
  MatchOptions matching;
  TriangulationOptions triangulation;
  KeypointRefinementOptions keypoint_refinement;  // images only (RefinePoses)
  BundleOptions bundle;

  // Too few features: fewer usable tracks than this keeps the input poses.
  int min_tracks = 30;
  // A view with fewer observations than this is not refined (held at its given pose).
  int min_observations_per_view = 12;
  // After the first round (poses still rough), observations reprojecting farther than
  // initial_outlier_threshold_px are dropped; after later rounds those beyond
  // outlier_threshold_px. The tight final threshold matters: on rendered scenes 1-3 px
  // mismatches (~1% of observations) otherwise pull weakly constrained views by tenths of a
  // degree (docs/pose-refinement.md).
  // Later thresholds adapt to the noise: max(outlier_threshold_px, outlier_sigmas x sigma) with
  // sigma estimated robustly from the median error (median / 1.1774 for 2-D Gaussian errors).
  // 0.5 px suits re-located keypoints (0.04-0.1 px RMS): 1 px left ~0.5-1 px mismatches that
  // pulled weak views by 0.1-0.3 deg on the paper's stations.
  double initial_outlier_threshold_px = 3.0;
  double outlier_threshold_px = 0.5;
  double outlier_sigmas = 3.0;
  int rounds = 3;  // round 1 without the table constraint, then with it
  // The rounds before the final solve only sort inliers from outliers: they stop after this many
  // iterations or at a relative cost change of 1e-6. With Cauchy loss and observations pixels off,
  // Levenberg-Marquardt otherwise crawls on (100 iterations, cost changes of 1e-8 on DTU scan 24).
  int round_max_iterations = 25;

  // Table plane (z = 0): candidates are tracks not on the object (masks) whose triangulated
  // point lies within table_search_m of z = 0 on a plane tilted less than max_table_tilt_deg;
  // a RANSAC plane with inlier tolerance table_inlier_m picks the table points among them.
  bool use_table_plane = true;
  double table_search_m = 0.05;
  double max_table_tilt_deg = 10.0;
  double table_inlier_m = 0.002;
  int min_table_points = 15;
  double mask_margin_px = 4.0;  // background tracks keep this distance from the object mask
  // With masks: keypoints whose support comes closer than this to the silhouette contour are
  // dropped (see RemoveFeaturesNearContour); < 0 keeps them all.
  double contour_margin_px = 2.0;

  // Acceptance: the refined poses are kept only when they lower the reprojection RMS (same
  // observations, points re-fitted for the given poses) by at least this fraction. Exact given
  // poses lower it by the freedom added plus systematic keypoint errors: 5-25% measured on
  // rendered scenes (docs/pose-refinement.md); pose errors of 0.5 deg give 90% and more.
  double min_rms_improvement = 0.33;
  // Safety: a refined pose moving farther than this from its given pose rejects the result.
  double max_rotation_change_deg = 10.0;
  double max_center_change_m = 0.1;
  // Observability: a view whose posterior leaves more than this fraction of its prior variance
  // in some direction (its standard deviation there shrinks by less than 2x for 0.25) is not
  // determined by the images; it is held at its given pose and reported (0 < x <= 1; 1 keeps
  // every view refined).
  double max_prior_share = 0.25;

  // Threads of every stage (features, matching, re-location, Ceres); 0: all cores. Overrides
  // bundle.num_threads.
  int num_threads = 0;
  bool progress = true;  // per-stage progress with an ETA on stderr (fvg::Progress)

  bool Check(std::string* why = nullptr) const;
};

enum class PoseRefinementStatus {
  kRefined,                 // refined poses returned
  kKeptAlreadyConsistent,   // given poses already agree with the images: kept
  kKeptTooFewFeatures,      // not enough tracks (e.g. images without texture): kept
  kKeptSolverFailed,        // Ceres failed or the result moved implausibly far: kept
};
std::string PoseRefinementStatusName(PoseRefinementStatus status);

enum class ViewStatus {
  kRefined,
  kHeldTooFewObservations,  // fewer than min_observations_per_view
  kHeldNotObservable,       // not tied to the other views by tracks, or the images leave more
                            // than max_prior_share of its prior variance given the other poses
};
std::string ViewStatusName(ViewStatus status);

struct ViewRefinementStats {
  int features = 0;
  int observations = 0;        // in the final problem
  ViewStatus status = ViewStatus::kHeldTooFewObservations;
  bool refined = false;        // status == kRefined (false: held at the given pose)
  double rotation_change_deg = 0.0;  // refined vs given
  double center_change_m = 0.0;
  double rms_before_px = 0.0;
  double rms_after_px = 0.0;
  double median_after_px = 0.0;
  double max_after_px = 0.0;
  // Posterior uncertainty of the refined pose; for a view held as not observable, the one
  // that made it so.
  PoseUncertainty uncertainty;
  std::string note;  // why a view is held
};

// Wall time of each stage (ms); the image stages are 0 for RefinePosesFromTracks.
struct StageTimes {
  double read_ms = 0.0;          // RefineDatasetPoses: images and masks
  double features_ms = 0.0;
  double pairs_ms = 0.0;         // pair selection
  double matching_ms = 0.0;
  double tracks_ms = 0.0;        // union-find and mask labels
  double triangulation_ms = 0.0;
  double relocation_ms = 0.0;    // ECC keypoint re-location
  double bundle_ms = 0.0;        // every bundle-adjustment round
  double uncertainty_ms = 0.0;   // covariance of the poses
  double acceptance_ms = 0.0;    // the given poses' reprojection error (structure-only solves)
  Json ToJson() const;
};

struct PoseRefinementSummary {
  PoseRefinementStatus status = PoseRefinementStatus::kKeptTooFewFeatures;
  std::string message;         // one line saying what happened and why
  int sift_first_octave = 0;   // the one DetectViewFeatures used (images only)
  int pairs_selected = 0;      // pairs the given poses say overlap
  int pairs_matched = 0;
  std::vector<PairMatches> pairs;  // matched pairs (counts only; `matches` emptied)
  int tracks = 0;              // built from matches
  TrackBuildStats track_building;  // images only
  KeypointRefinementStats keypoint_refinement;  // images only
  int tracks_triangulated = 0; // usable in the bundle adjustment
  int table_points = 0;        // constrained to z = 0
  int observations = 0;
  bool table_constraint_used = false;
  // The shared camera-frame hand-eye correction H (cam_from_world = H * P_i), when estimated
  // (options.bundle.estimate_hand_eye): the identity otherwise.
  bool hand_eye_estimated = false;
  Rigid3d hand_eye;
  // The table plane as the *given* poses (first round) see it: its tilt and height say how
  // far the shared offset's tilt and height were off.
  double table_tilt_before_deg = 0.0;
  double table_height_before_m = 0.0;
  double rms_before_px = 0.0;  // given poses, points re-fitted (same observations, same model)
  double rms_after_px = 0.0;   // refined poses
  double rms_before_unconstrained_px = 0.0;  // given poses, table points free in z
  std::vector<double> error_quantiles_before_px;  // 50th, 90th, 99th percentile
  std::vector<double> error_quantiles_after_px;
  std::vector<ViewRefinementStats> views;
  int views_not_observable = 0;
  std::vector<BundleSummary> rounds;  // one per bundle-adjustment round
  std::vector<double> outlier_thresholds_px;  // applied after each round
  BundleSummary final_solve;          // the last round (what summary.json's "solver" shows)
  double time_ms = 0.0;
  StageTimes stages;
  Json ToJson() const;
};

struct PoseRefinementResult {
  std::vector<Rigid3d> cam_from_world;   // refined, or the given ones when kept
  PoseRefinementSummary summary;
  // Scene points of the last round (table points have z = 0), for inspection.
  std::vector<Eigen::Vector3d> points;
  std::vector<bool> point_on_table;
  bool Refined() const { return summary.status == PoseRefinementStatus::kRefined; }
};

// Re-locates the observations of the tracks it is given, in place (RefinePoses passes the ECC
// re-location of RefineTrackKeypoints). RefinePosesFromTracks calls it once, after the first
// round, with the tracks that survived it (their inlier observations only).
using KeypointRelocation = std::function<KeypointRefinementStats(std::vector<Track>* tracks)>;

// From tracks (pixel observations of scene points) and the given cameras. Throws fvg::Error
// for invalid cameras (NaN, non-unit quaternion) or observations naming a missing view.
PoseRefinementResult RefinePosesFromTracks(const std::vector<Camera>& given_cameras,
                                           const std::vector<Track>& tracks,
                                           const PoseRefinementOptions& options,
                                           const KeypointRelocation& relocate = {});

// From images (8-bit grey or BGR, one per camera) and optional masks (empty vector, or one
// per camera with empty Mats allowed). Throws fvg::Error for an empty image, a size that does
// not match its camera, or invalid cameras.
PoseRefinementResult RefinePoses(const std::vector<Camera>& given_cameras,
                                 const std::vector<cv::Mat>& images,
                                 const std::vector<cv::Mat>& masks,
                                 const PoseRefinementOptions& options);

// Reads the dataset's images and masks. Throws fvg::Error naming the view and file when a view
// has no image, the file is missing or unreadable, or a pose is invalid.
PoseRefinementResult RefineDatasetPoses(const Dataset& dataset, const PoseRefinementOptions& options);

}  // namespace fvg
