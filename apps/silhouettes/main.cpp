// fvg-silhouettes: blob analysis of every view of a dataset (stage 2). Writes a dataset
// folder whose views all have masks, with each mask's centroid and the views' silhouette
// consistency in summary.json (docs/reconstruction.md, "Silhouettes").
#include <algorithm>
#include <filesystem>
#include <sstream>

#include "fvg/app/app.h"
#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/core/progress.h"
#include "fvg/io/dataset.h"
#include "fvg/io/image_io.h"
#include "fvg/recon/dataset_silhouettes.h"
#include "fvg/silhouette/silhouette.h"

namespace fs = std::filesystem;

namespace {
// "B,G,R" of a colour key (the form --key-colour reads).
std::string KeyColourText(const cv::Scalar& bgr) {
  return std::to_string(static_cast<int>(bgr[0])) + "," + std::to_string(static_cast<int>(bgr[1])) + "," +
         std::to_string(static_cast<int>(bgr[2]));
}
}  // namespace

int main(int argc, char** argv) {
  fvg::DatasetSilhouetteOptions options;
  fvg::SilhouetteOptions& image = options.image;
  std::string dataset_path, out_dir, threshold_mode = fvg::ToString(image.threshold_mode), key_colour = KeyColourText(image.key_colour),
                                     holes = fvg::ToString(options.holes), suspects = fvg::ToString(options.suspects),
                                     outside = fvg::ToString(options.setup.hull.outside_image);
  bool all_blobs = false, allow_full = false, no_consistency = false;
  double full_fraction = 0.99;
  CLI::Option *dilate = nullptr, *erode = nullptr, *closing = nullptr, *margin = nullptr, *small_holes = nullptr,
              *blob_fraction = nullptr, *holes_option = nullptr;
  return fvg::RunApp(
      "fvg-silhouettes",
      "Silhouettes by blob analysis. Defaults for photos of an object on a uniform background: threshold from the\n"
      "image (difference to the border's background colour, Otsu + hysteresis), closing, small-hole filling and a\n"
      "margin sized by the object, large holes kept where another view sees through them, and a consistency check\n"
      "of every view against the others' hull. Views that carry a mask keep it unless --from-images is given.",
      argc, argv,
      [&](CLI::App& app) {
        app.add_option("--dataset", dataset_path, "Input dataset folder (or its dataset.json)")->required();
        app.add_option("--out", out_dir, "Output dataset folder")->required();
        fvg::AddThresholdOptions(app, threshold_mode, image.threshold);
        app.add_option("--smoothing", image.smoothing_px, "auto: Gaussian sigma of the difference image (px)")
            ->capture_default_str();
        app.add_option("--low-fraction", image.low_fraction, "auto: hysteresis low level / Otsu level")
            ->capture_default_str();
        app.add_option("--key-colour", key_colour, "Background colour for colour-key, as B,G,R")
            ->capture_default_str();
        app.add_option("--key-tolerance", image.key_tolerance, "Max BGR distance of background pixels")
            ->capture_default_str();
        app.add_flag("--invert", image.invert, "Object darker than the background (fixed, otsu)");
        dilate = app.add_option("--dilate", image.dilate_iterations,
                                "Dilation iterations before erosion (given: the classic recipe form, see --help of --closing)")
                     ->capture_default_str();
        erode = app.add_option("--erode", image.erode_iterations, "Erosion iterations after dilation")
                    ->capture_default_str();
        app.add_option("--kernel", image.kernel_size, "Structuring element of --dilate/--erode (odd, elliptic)")
            ->capture_default_str();
        closing = app.add_option("--closing", image.closing_fraction,
                                 "Closing radius / object scale (0 = none; off by default with --dilate/--erode)")
                      ->capture_default_str();
        margin = app.add_option("--margin", image.margin_fraction,
                                "Safety margin (final dilation) / object scale (0 = none; off with --dilate/--erode)")
                     ->capture_default_str();
        small_holes = app.add_option("--small-holes", image.small_hole_fraction,
                                     "Holes below this fraction of the object's area are filled (off with --dilate/--erode)")
                          ->capture_default_str();
        app.add_option("--object-scale", image.object_scale_px,
                       "Object scale in pixels for the relative sizes (0 = median over the views of sqrt(area/pi))")
            ->capture_default_str();
        app.add_option("--min-area", image.min_blob_area, "Smallest blob kept (pixels)")->capture_default_str();
        blob_fraction = app.add_option("--blob-fraction", image.blob_fraction,
                                       "Keep blobs of at least this fraction of the largest (1 = the largest only)")
                            ->capture_default_str();
        app.add_flag("--all-blobs", all_blobs, "Keep every blob of at least --min-area");
        app.add_flag("--fill-holes", image.fill_holes, "Fill every hole (real holes are kept by default)");
        holes_option = app.add_option("--holes", holes,
                                      "Large holes: across-views (kept where another view sees through them) or keep")
                           ->check(CLI::IsMember({"across-views", "keep"}))
                           ->capture_default_str();
        app.add_flag("--from-images", options.from_images, "Threshold the images even where the dataset has masks");
        app.add_flag("--clean-masks", options.clean_masks, "Apply the cleaning to the dataset's own masks too");
        app.add_flag("--allow-full", allow_full, "Accept silhouettes covering (almost) the whole image");
        app.add_flag("--no-consistency", no_consistency, "Skip the silhouette consistency check");
        fvg::AddSuspectViewsOption(app, suspects);
        fvg::AddOutsideImageOption(app, outside);
        app.add_flag("--true-poses", options.setup.use_true_poses, "Use cam_from_world_true where the dataset has it");
      },
      [&] {
        fvg::Stopwatch watch;
        fvg::ParseOptionValues([&] {
          image.threshold_mode = fvg::ParseThresholdMode(threshold_mode);
          if (all_blobs) image.blob_fraction = 0.0;
          // The classic recipe form: the iterative filter and the largest blob alone, unless the
          // relative steps are asked for too.
          const bool classic = dilate->count() > 0 || erode->count() > 0;
          if (classic) {
            if (closing->count() == 0) image.closing_fraction = 0.0;
            if (margin->count() == 0) image.margin_fraction = 0.0;
            if (small_holes->count() == 0) image.small_hole_fraction = 0.0;
            if (blob_fraction->count() == 0 && !all_blobs) image.blob_fraction = 1.0;
            if (holes_option->count() == 0) holes = "keep";
          }
          options.holes = fvg::ParseHoleMode(holes);
          options.consistency = !no_consistency;
          options.suspects = fvg::ParseSuspectAction(suspects);
          options.setup.hull.outside_image = fvg::ParseOutsideImagePolicy(outside);
          std::stringstream ss(key_colour);
          double c[3];
          char comma;
          fvg::Require(static_cast<bool>(ss >> c[0] >> comma >> c[1] >> comma >> c[2]),
                       "--key-colour: expected B,G,R (e.g. 0,255,0), got '" + key_colour + "'");
          image.key_colour = cv::Scalar(c[0], c[1], c[2]);
          std::string why;
          fvg::Require(options.Check(&why), "invalid options: ", why);
        });
        const fvg::Dataset input = fvg::ReadDataset(dataset_path);
        // --out may be the input folder: the input is read from it untouched while the new
        // folder is written; the images are then carried over instead of copied.
        std::error_code ec;
        const bool same_folder = fs::exists(out_dir, ec) && fs::equivalent(out_dir, input.root, ec);
        const fvg::DatasetSilhouettes result = fvg::ComputeDatasetSilhouettes(input, options);
        for (std::size_t i = 0; i < input.views.size(); ++i) {
          const fvg::Silhouette& s = result.silhouettes[i];
          const double fraction = s.area_px / (static_cast<double>(s.mask.cols) * s.mask.rows);
          fvg::Require(allow_full || fraction < full_fraction,
                       result.files[i].string() + ": the silhouette covers " + std::to_string(100.0 * fraction) +
                           "% of the image (background not separated; try another --threshold or --invert, or "
                           "--allow-full)");
        }
        for (const std::string& note : result.notes) fvg::LogInfo("note: " + note);
        if (result.consistency)
          for (const std::string& line : fvg::SuspectLines(*result.consistency))
            fvg::LogInfo("warning: " + line + " (--suspect-views " + suspects + ")");
        const fs::path out_root = fvg::OpenOutputFolder(out_dir);
        fvg::Dataset output = input;
        output.root = out_root;
        output.views.clear();
        fvg::EnsureDirectory(out_root / "masks");
        if (!same_folder) fvg::EnsureDirectory(out_root / "images");
        fvg::Json views = fvg::Json::array();
        auto dropped = [&](std::size_t i) {
          return std::find(result.dropped.begin(), result.dropped.end(), i) != result.dropped.end();
        };
        for (std::size_t i = 0; i < input.views.size(); ++i) {
          const fvg::DatasetView& view = input.views[i];
          const fvg::Silhouette& s = result.silhouettes[i];
          int holes_count = 0;
          for (const auto& c : s.contours) holes_count += c.is_hole;
          fvg::Json entry = {{"name", view.name},
                             {"source", result.sources[i]},
                             {"centroid", {s.centroid.x(), s.centroid.y()}},
                             {"area_px", s.area_px},
                             {"bbox", {s.bbox.x, s.bbox.y, s.bbox.width, s.bbox.height}},
                             {"touches_border", s.touches_border},
                             {"contours", static_cast<int>(s.contours.size()) - holes_count},
                             {"holes", holes_count},
                             {"holes_filled", s.holes_filled},
                             {"dropped", dropped(i)}};
          if (result.sources[i] == "image") {
            entry["threshold_high"] = s.threshold_high;
            entry["threshold_low"] = s.threshold_low;
            entry["blobs"] = s.blobs_kept;
            entry["object_scale_px"] = s.object_scale_px;
            entry["closing_radius_px"] = s.closing_radius_px;
            entry["margin_px"] = s.margin_px;
            if (image.threshold_mode == fvg::ThresholdMode::kAuto)
              entry["background_bgr"] = {s.background_bgr.x(), s.background_bgr.y(), s.background_bgr.z()};
          }
          if (result.consistency) entry["consistency"] = result.consistency->views[i].ToJson();
          views.push_back(entry);
          if (dropped(i)) continue;
          fvg::DatasetView out_view = view;
          const std::string mask_rel = "masks/" + view.name + ".png";
          fvg::WriteImageAtomic(out_root / mask_rel, s.mask);
          out_view.mask = mask_rel;
          if (!same_folder) {
            const std::string image_rel = "images/" + view.name + fs::path(view.image).extension().string();
            fvg::LinkOrCopyFile(input.ImagePath(i), out_root / image_rel);
            out_view.image = image_rel;
          }
          output.views.push_back(std::move(out_view));
        }
        if (!same_folder && !input.ground_truth_mesh.empty() && fs::exists(input.GroundTruthMeshPath())) {
          fvg::LinkOrCopyFile(input.GroundTruthMeshPath(), out_root / input.ground_truth_mesh);
        }
        fvg::WriteDatasetJson(output);
        fvg::Json summary;
        summary["dataset"] = fs::absolute(input.root).string();
        summary["views"] = views;
        summary["object_scale_px"] = result.object_scale_px;
        summary["options"] = {{"threshold", fvg::ToString(image.threshold_mode)},
                              {"threshold_value", image.threshold},
                              {"smoothing_px", image.smoothing_px},
                              {"low_fraction", image.low_fraction},
                              {"invert", image.invert},
                              {"dilate", image.dilate_iterations},
                              {"erode", image.erode_iterations},
                              {"kernel", image.kernel_size},
                              {"closing", image.closing_fraction},
                              {"margin", image.margin_fraction},
                              {"small_holes", image.small_hole_fraction},
                              {"min_area", image.min_blob_area},
                              {"blob_fraction", image.blob_fraction},
                              {"fill_holes", image.fill_holes},
                              {"holes", holes},
                              {"from_images", options.from_images},
                              {"clean_masks", options.clean_masks},
                              {"suspect_views", suspects}};
        std::vector<std::string> names;
        for (const auto& v : input.views) names.push_back(v.name);
        if (result.holes) summary["holes_across_views"] = result.holes->ToJson(names);
        if (result.consistency) {
          summary["consistency"] = result.consistency->ToJson();
        } else {
          summary["consistency"] = nullptr;
        }
        summary["notes"] = result.notes;
        fvg::Json dropped_names = fvg::Json::array(), repaired_names = fvg::Json::array();
        for (std::size_t v : result.dropped) dropped_names.push_back(input.views[v].name);
        for (std::size_t v : result.repaired) repaired_names.push_back(input.views[v].name);
        summary["dropped_views"] = dropped_names;
        summary["repaired_views"] = repaired_names;
        summary["time_ms"] = watch.ElapsedMs();
        fvg::WriteSummary(out_root, "fvg-silhouettes", summary);
        fvg::LogInfo("wrote " + std::to_string(output.views.size()) + " masks to " + (fs::path(out_dir) / "masks").string());
      });
}
