// fvg-refine-poses: refines the given camera poses of a dataset with image features and a Ceres
// bundle adjustment (stage 4) and writes a dataset folder with the refined poses.
// Images, masks and the ground-truth mesh are hard-linked (or copied) into the output; every
// file is written atomically and dataset.json last, so a folder with a dataset.json is whole.
#include <filesystem>
#include <set>
#include <string>

#include "fvg/app/app.h"
#include "fvg/calib/pose_errors.h"
#include "fvg/calib/pose_refinement.h"
#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/io/dataset.h"
#include "fvg/io/mesh_io.h"

namespace fs = std::filesystem;


int main(int argc, char** argv) {
  fs::path dataset_dir, out;
  fvg::PoseRefinementOptions options;
  std::string detector = fvg::FeatureDetectorName(options.features.detector), loss = fvg::RobustLossName(options.bundle.loss), align;
  std::string schur = fvg::SchurSolverName(options.bundle.schur_solver);
  std::string first_octave =
      options.features.auto_first_octave ? "auto" : std::to_string(options.features.sift_first_octave);
  double prior_translation_mm = options.bundle.prior_center_sigma_m * 1e3;
  double expected_translation_mm = options.matching.expected_translation_error_m * 1e3;
  double table_inlier_mm = options.table_inlier_m * 1e3;
  double hand_eye_prior_mm = options.bundle.hand_eye_prior_translation_m * 1e3;
  std::string hand_eye = options.bundle.estimate_hand_eye ? "on" : "off";
  std::string keypoint_refinement = options.keypoint_refinement.enabled ? "on" : "off";
  bool no_table = false, copy_only = false, keep_input = false, write_points = false, use_true = false;

  auto configure = [&](CLI::App& app) {
    app.add_option("--dataset", dataset_dir, "Input dataset folder (or its dataset.json)")->required();
    app.add_option("--out", out, "Output dataset folder (refined poses)")->required();
    app.add_option("--detector", detector, "Features: sift or orb")
        ->check(CLI::IsMember({"sift", "orb"}))->capture_default_str();
    app.add_option("--max-features", options.features.max_features_per_view, "Features per view")
        ->capture_default_str();
    app.add_option("--sift-contrast", options.features.sift_contrast_threshold,
                   "SIFT contrast threshold (lower: more features on faint texture)")->capture_default_str();
    app.add_option("--sift-first-octave", first_octave,
                   "SIFT's first octave: -1 doubles the image (finest blobs, ~5x the time), 0 starts at its "
                   "resolution, auto: -1 up to --auto-octave-mpx megapixels in all views")
        ->check(CLI::IsMember({"auto", "-1", "0"}))->capture_default_str();
    app.add_option("--auto-octave-mpx", options.features.auto_octave_max_megapixels,
                   "With --sift-first-octave auto: the largest total image size (Mpx) that gets octave -1")
        ->capture_default_str();
    app.add_option("--max-pairs-per-view", options.matching.max_pairs_per_view,
                   "Match each view with at most this many others, the closest in viewing direction (0: all)")
        ->capture_default_str();
    app.add_option("--max-pair-angle-deg", options.matching.max_pair_angle_deg,
                   "Do not match views whose viewing directions differ by more (deg)")->capture_default_str();
    app.add_option("--min-pair-overlap", options.matching.min_pair_overlap,
                   "Do not match views that see less of each other's image at the scene depth (fraction, 0: off)")
        ->capture_default_str();
    app.add_option("--guided-px", options.matching.guided_threshold_px,
                   "Guided matching: distance to the verified epipolar line (px; 0: no guided pass)")->capture_default_str();
    app.add_option("--ratio", options.matching.ratio, "Lowe ratio test (guided pass)")->capture_default_str();
    app.add_option("--coarse-ratio", options.matching.coarse_ratio,
                   "Lowe ratio test of the first, unguided pass (stricter: shorter RANSAC)")->capture_default_str();
    app.add_option("--ecc-iterations", options.keypoint_refinement.max_iterations,
                   "Iterations of each ECC alignment (keypoint re-location)")->capture_default_str();
    app.add_option("--expected-rotation-error-deg", options.matching.expected_rotation_error_deg,
                   "Bound on the given poses' rotation error (epipolar pre-filter)")->capture_default_str();
    app.add_option("--expected-translation-error-mm", expected_translation_mm,
                   "Bound on the given poses' position error (epipolar pre-filter)")->capture_default_str();
    app.add_option("--pixel-sigma", options.bundle.pixel_sigma, "Keypoint standard deviation (px)")
        ->capture_default_str();
    app.add_option("--loss", loss, "Robust loss: huber, cauchy or none")
        ->check(CLI::IsMember({"huber", "cauchy", "none"}))->capture_default_str();
    app.add_option("--loss-scale", options.bundle.loss_scale, "Robust loss scale (in pixel sigmas)")
        ->capture_default_str();
    app.add_option("--prior-rotation-deg", options.bundle.prior_rotation_sigma_deg,
                   "Prior stiffness: rotation standard deviation of each given pose (deg)")->capture_default_str();
    app.add_option("--prior-translation-mm", prior_translation_mm,
                   "Prior stiffness: camera-centre standard deviation of each given pose (mm)")
        ->capture_default_str();
    app.add_option("--keypoint-refinement", keypoint_refinement,
                   "Re-locate each track's observations by affine patch alignment (ECC): on or off")
        ->check(CLI::IsMember({"on", "off"}))->capture_default_str();
    app.add_option("--hand-eye", hand_eye,
                   "Estimate one shared camera-frame (hand-eye) correction for all views: on or off")
        ->check(CLI::IsMember({"on", "off"}))->capture_default_str();
    app.add_option("--hand-eye-prior-deg", options.bundle.hand_eye_prior_rotation_deg,
                   "Weak prior of the hand-eye correction about the identity: rotation sigma (deg, <= 0: none)")
        ->capture_default_str();
    app.add_option("--hand-eye-prior-mm", hand_eye_prior_mm,
                   "Weak prior of the hand-eye correction: translation sigma (mm, <= 0: none)")->capture_default_str();
    app.add_option("--outlier-px", options.outlier_threshold_px, "Observation outlier threshold after round 1 (px; at least outlier-sigmas x the robust noise estimate)")
        ->capture_default_str();
    app.add_option("--outlier-sigmas", options.outlier_sigmas,
                   "Outlier threshold in robust noise sigmas (the larger of this and --outlier-px applies)")
        ->capture_default_str();
    app.add_option("--initial-outlier-px", options.initial_outlier_threshold_px,
                   "Outlier threshold after the first round (px)")->capture_default_str();
    app.add_option("--min-tracks", options.min_tracks, "Fewer usable tracks keep the input poses")
        ->capture_default_str();
    app.add_option("--min-improvement", options.min_rms_improvement,
                   "Keep the input unless the reprojection RMS drops by this fraction")->capture_default_str();
    app.add_option("--table-inlier-mm", table_inlier_mm, "Table-plane inlier tolerance (mm)")->capture_default_str();
    app.add_flag("--no-table-plane", no_table, "Do not anchor tilt and height with the table plane z = 0");
    fvg::AddThreadsOption(app, options.num_threads, "features, matching and the bundle adjustment");
    app.add_option("--schur-solver", schur, "Ceres Schur complement solver: sparse or dense")
        ->check(CLI::IsMember({"sparse", "dense"}))->capture_default_str();
    app.add_option("--max-prior-share", options.max_prior_share,
                   "Hold a view whose pose keeps more than this fraction of its prior variance (not observable; 1: never)")
        ->capture_default_str();
    app.add_flag("--copy", copy_only, "Copy images and masks instead of hard-linking them");
    app.add_flag("--points", write_points, "Also write points.ply (triangulated tracks; table flag)");
    app.add_flag("--keep-input", keep_input, "Skip refinement: write the given poses (with --align-to-truth)");
    app.add_flag("--use-true-poses", use_true,
                 "MEASUREMENT ONLY: skip refinement and write cam_from_world_true as the poses");
    app.add_option("--align-to-truth", align,
                   "MEASUREMENT ONLY: write the poses after their best 'rigid' or 'similarity' alignment "
                   "to cam_from_world_true (removes the shared offset images cannot see)")
        ->check(CLI::IsMember({"rigid", "similarity"}));
  };

  auto run = [&] {
    fvg::ParseOptionValues([&] {  // bad values are command-line errors (exit 2)
    options.features.detector = fvg::ParseFeatureDetector(detector);
    options.bundle.loss = fvg::ParseRobustLoss(loss);
    options.bundle.schur_solver = fvg::ParseSchurSolver(schur);
    fvg::Require(first_octave == "auto" || first_octave == "-1" || first_octave == "0",
                 "--sift-first-octave must be auto, -1 or 0, not '" + first_octave + "'");
    options.features.auto_first_octave = first_octave == "auto";
    if (first_octave != "auto") options.features.sift_first_octave = std::stoi(first_octave);
    options.bundle.prior_center_sigma_m = prior_translation_mm * 1e-3;
    options.matching.expected_translation_error_m = expected_translation_mm * 1e-3;
    options.table_inlier_m = table_inlier_mm * 1e-3;
    options.use_table_plane = !no_table;
    options.bundle.hand_eye_prior_translation_m = hand_eye_prior_mm * 1e-3;
    fvg::Require(hand_eye == "on" || hand_eye == "off", "--hand-eye must be on or off, not '" + hand_eye + "'");
    options.bundle.estimate_hand_eye = hand_eye == "on";
    fvg::Require(keypoint_refinement == "on" || keypoint_refinement == "off",
                 "--keypoint-refinement must be on or off, not '" + keypoint_refinement + "'");
    options.keypoint_refinement.enabled = keypoint_refinement == "on";
    std::string why;
    fvg::Require(options.Check(&why), "options: ", why);
    fvg::Require(align.empty() || align == "rigid" || align == "similarity",
                 "--align-to-truth must be rigid or similarity, not '" + align + "'");
    });

    const fvg::Dataset input = fvg::ReadDataset(dataset_dir, true);
    const fs::path out_abs = fs::weakly_canonical(fs::absolute(out));
    fvg::RequireOption(out_abs != fs::weakly_canonical(fs::absolute(input.root)),
                       out.string() + ": the output folder must differ from the input dataset folder");
    const fs::path dir = fvg::OpenOutputFolder(out);  // --out changes only on success

    std::vector<fvg::Rigid3d> given, refined;
    for (const auto& v : input.views) given.push_back(v.cam_from_world);
    fvg::Json summary_json;
    fvg::PoseRefinementResult result;
    if (use_true) {
      for (std::size_t i = 0; i < input.views.size(); ++i) {
        fvg::Require(input.views[i].cam_from_world_true.has_value(),
                     "--use-true-poses: view " + input.views[i].name + " has no cam_from_world_true");
        refined.push_back(*input.views[i].cam_from_world_true);
      }
      summary_json["status"] = "true_poses_by_request";
      summary_json["message"] = "--use-true-poses: poses are the ground truth";
    } else if (keep_input) {
      refined = given;
      summary_json["status"] = "kept_input_by_request";
      summary_json["message"] = "--keep-input: no refinement";
    } else {
      result = fvg::RefineDatasetPoses(input, options);
      refined = result.cam_from_world;
      summary_json = result.summary.ToJson();
    }
    fvg::LogInfo(summary_json.value("message", std::string()));

    // Errors against the truth when the dataset has it (synthetic data).
    bool has_truth = true;
    std::vector<fvg::Rigid3d> truth;
    for (const auto& v : input.views) {
      if (!v.cam_from_world_true) has_truth = false;
      else truth.push_back(*v.cam_from_world_true);
    }
    if (has_truth) {
      const fvg::PoseComparison before = fvg::ComparePoses(given, truth);
      const fvg::PoseComparison after = fvg::ComparePoses(refined, truth);
      summary_json["pose_errors"] = fvg::Json{{"given", before.ToJson()}, {"refined", after.ToJson()}};
      if (!align.empty()) {
        refined = fvg::ApplySharedOffset(refined, align == "rigid" ? after.rigid_offset : after.similarity_offset);
        summary_json["aligned_to_truth"] = align;
      }
    } else {
      fvg::Require(align.empty(), "--align-to-truth needs cam_from_world_true in every view");
    }

    // Files first (linked or copied), dataset.json last.
    fvg::Dataset output = input;
    output.root = dir;
    std::set<std::string> files;
    for (const auto& v : input.views) {
      files.insert(v.image);
      if (!v.mask.empty()) files.insert(v.mask);
      for (const char* key : {"mask_true", "depth"}) {
        if (v.extra.contains(key) && v.extra[key].is_string()) files.insert(v.extra[key].get<std::string>());
      }
    }
    if (!input.ground_truth_mesh.empty()) files.insert(input.ground_truth_mesh);
    for (const std::string& rel : files) {
      fvg::Require(fvg::IsConfinedRelativePath(rel), input.root.string() + "/dataset.json: path '" + rel +
                                                         "' leaves the dataset folder; cannot copy it");
      if (!fs::exists(input.root / rel)) continue;  // optional extras only (images are checked)
      fvg::LinkOrCopyFile(input.root / rel, dir / rel, copy_only);
    }
    for (std::size_t i = 0; i < output.views.size(); ++i) {
      output.views[i].extra["cam_from_world_given"] = fvg::ToJson(given[i]);
      output.views[i].cam_from_world = refined[i];
    }
    output.extra["pose_refinement"] = fvg::Json{{"status", summary_json.value("status", std::string())},
                                                {"message", summary_json.value("message", std::string())}};
    if (!align.empty()) output.extra["pose_refinement"]["aligned_to_truth"] = align;

    if (write_points && !result.points.empty()) {
      fvg::PointCloud cloud;
      cloud.points = result.points;
      std::vector<int> table;
      for (const bool t : result.point_on_table) table.push_back(t ? 1 : 0);
      cloud.int_properties["on_table"] = table;
      fvg::WritePointCloudPly(dir / "points.ply", cloud);
    }
    summary_json["options"] = fvg::Json{
        {"detector", detector},
        {"max_features", options.features.max_features_per_view},
        {"sift_first_octave", first_octave},
        {"max_pairs_per_view", options.matching.max_pairs_per_view},
        {"min_pair_overlap", options.matching.min_pair_overlap},
        {"guided_px", options.matching.guided_threshold_px},
        {"threads", options.num_threads},
        {"schur_solver", schur},
        {"max_prior_share", options.max_prior_share},
        {"pixel_sigma", options.bundle.pixel_sigma},
        {"loss", loss},
        {"loss_scale", options.bundle.loss_scale},
        {"prior_rotation_sigma_deg", options.bundle.prior_rotation_sigma_deg},
        {"prior_center_sigma_m", options.bundle.prior_center_sigma_m},
        {"table_plane", options.use_table_plane},
        {"hand_eye", options.bundle.estimate_hand_eye},
        {"keypoint_refinement", options.keypoint_refinement.enabled},
        {"hand_eye_prior_rotation_sigma_deg", options.bundle.hand_eye_prior_rotation_deg},
        {"hand_eye_prior_translation_sigma_m", options.bundle.hand_eye_prior_translation_m},
        {"outlier_threshold_px", options.outlier_threshold_px},
        {"min_rms_improvement", options.min_rms_improvement}};
    summary_json["dataset"] = (out / "dataset.json").string();
    summary_json["input"] = (input.root / "dataset.json").string();
    fvg::WriteSummary(dir, "fvg-refine-poses", summary_json);
    fvg::WriteDatasetJson(output);
  };
  return fvg::RunApp("fvg-refine-poses",
                     "Refine a dataset's camera poses with image features and bundle adjustment (Ceres)",
                     argc, argv, configure, run);
}
