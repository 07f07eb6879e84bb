// fvg-silhouettes: blob analysis of every view of a dataset (SPEC stage 2). Writes a dataset
// folder whose views all have masks, with each mask's centroid in summary.json.
#include <filesystem>
#include <sstream>

#include "fvg/app/app.h"
#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/core/progress.h"
#include "fvg/io/dataset.h"
#include "fvg/io/image_io.h"
#include "fvg/silhouette/silhouette.h"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  std::string dataset_path, out_dir, threshold_mode = "otsu", key_colour = "0,255,0";
  fvg::SilhouetteOptions options;
  bool from_images = false, clean_masks = false, all_blobs = false, allow_full = false;
  double full_fraction = 0.99;
  return fvg::RunApp(
      "fvg-silhouettes",
      "Silhouettes by blob analysis (threshold, dilation/erosion, the object's blob, centroid, contours).\n"
      "Views that carry a mask keep it (optionally cleaned) unless --from-images is given.",
      argc, argv,
      [&](CLI::App& app) {
        app.add_option("--dataset", dataset_path, "Input dataset folder (or its dataset.json)")->required();
        app.add_option("--out", out_dir, "Output dataset folder")->required();
        app.add_option("--threshold", threshold_mode, "Threshold mode: fixed, otsu or colour-key")
            ->capture_default_str();
        app.add_option("--threshold-value", options.threshold, "Grey level for --threshold fixed (0..255)")
            ->capture_default_str();
        app.add_option("--key-colour", key_colour, "Background colour for colour-key, as B,G,R")
            ->capture_default_str();
        app.add_option("--key-tolerance", options.key_tolerance, "Max BGR distance of background pixels")
            ->capture_default_str();
        app.add_flag("--invert", options.invert, "Object darker than the background");
        app.add_option("--dilate", options.dilate_iterations, "Dilation iterations (before erosion)")
            ->capture_default_str();
        app.add_option("--erode", options.erode_iterations, "Erosion iterations (after dilation)")
            ->capture_default_str();
        app.add_option("--kernel", options.kernel_size, "Structuring element size (odd, elliptic)")
            ->capture_default_str();
        app.add_option("--min-area", options.min_blob_area, "Smallest blob kept (pixels)")->capture_default_str();
        app.add_flag("--fill-holes", options.fill_holes, "Fill holes of the blob (real holes are kept by default)");
        app.add_flag("--all-blobs", all_blobs, "Keep every blob of at least --min-area, not only the largest");
        app.add_flag("--from-images", from_images, "Threshold the images even where the dataset has masks");
        app.add_flag("--clean-masks", clean_masks,
                     "Apply the morphology and blob filters to the dataset's own masks too");
        app.add_flag("--allow-full", allow_full, "Accept silhouettes covering (almost) the whole image");
      },
      [&] {
        fvg::Stopwatch watch;
        fvg::ParseOptionValues([&] {
          options.threshold_mode = fvg::ParseThresholdMode(threshold_mode);
          options.keep_largest_blob = !all_blobs;
          std::stringstream ss(key_colour);
          double c[3];
          char comma;
          fvg::Require(static_cast<bool>(ss >> c[0] >> comma >> c[1] >> comma >> c[2]),
                       "--key-colour: expected B,G,R (e.g. 0,255,0), got '" + key_colour + "'");
          options.key_colour = cv::Scalar(c[0], c[1], c[2]);
          std::string why;
          fvg::Require(options.Check(&why), "invalid options: ", why);
        });
        const fvg::Dataset input = fvg::ReadDataset(dataset_path);
        // --out may be the input folder: the input is read from it untouched while the new
        // folder is written; the images are then carried over instead of copied.
        std::error_code ec;
        const bool same_folder = fs::exists(out_dir, ec) && fs::equivalent(out_dir, input.root, ec);
        const fs::path out_root = fvg::OpenOutputFolder(out_dir);
        fvg::Dataset output = input;
        output.root = out_root;
        fvg::EnsureDirectory(out_root / "masks");
        if (!same_folder) fvg::EnsureDirectory(out_root / "images");
        fvg::Json views = fvg::Json::array();
        fvg::Progress progress("silhouettes", input.views.size());
        for (std::size_t i = 0; i < input.views.size(); ++i) {
          const fvg::DatasetView& view = input.views[i];
          fvg::Silhouette s;
          std::string source;
          fs::path source_file;
          if (input.HasMask(i) && !from_images) {
            source = "mask";
            source_file = input.MaskPath(i);
            s = fvg::AnalyzeMask(fvg::ReadViewMask(input, i),
                                 clean_masks ? options : fvg::SilhouetteOptions::NoCleaning());
          } else {
            source = "image";
            source_file = input.ImagePath(i);
            const cv::Mat image = fvg::ReadImageUnchanged(source_file);
            fvg::Require(image.cols == view.camera.width && image.rows == view.camera.height,
                         source_file.string() + ": image is " + std::to_string(image.cols) + "x" +
                             std::to_string(image.rows) + " but the camera of view '" + view.name + "' is " +
                             std::to_string(view.camera.width) + "x" + std::to_string(view.camera.height));
            s = fvg::ExtractSilhouette(image, options);
          }
          fvg::Require(!s.empty(), source_file.string() + ": empty silhouette (no object blob of at least " +
                                       std::to_string(static_cast<int>(options.min_blob_area)) +
                                       " px); try another --threshold or --invert");
          const double fraction = s.area_px / (static_cast<double>(s.mask.cols) * s.mask.rows);
          fvg::Require(allow_full || fraction < full_fraction,
                       source_file.string() + ": the silhouette covers " + std::to_string(100.0 * fraction) +
                           "% of the image (background not separated; try another --threshold or --invert, or "
                           "--allow-full)");
          const std::string mask_rel = "masks/" + view.name + ".png";
          fvg::WriteImageAtomic(out_root / mask_rel, s.mask);
          output.views[i].mask = mask_rel;
          if (!same_folder) {
            const std::string image_rel = "images/" + view.name + fs::path(view.image).extension().string();
            fvg::LinkOrCopyFile(input.ImagePath(i), out_root / image_rel);
            output.views[i].image = image_rel;
          }
          int holes = 0;
          for (const auto& c : s.contours) holes += c.is_hole;
          views.push_back({{"name", view.name},
                           {"source", source},
                           {"centroid", {s.centroid.x(), s.centroid.y()}},
                           {"area_px", s.area_px},
                           {"bbox", {s.bbox.x, s.bbox.y, s.bbox.width, s.bbox.height}},
                           {"touches_border", s.touches_border},
                           {"contours", static_cast<int>(s.contours.size()) - holes},
                           {"holes", holes}});
          progress.Step(i + 1, view.name);
        }
        progress.Done();
        if (!same_folder && !input.ground_truth_mesh.empty() && fs::exists(input.GroundTruthMeshPath())) {
          fvg::LinkOrCopyFile(input.GroundTruthMeshPath(), out_root / input.ground_truth_mesh);
        }
        fvg::WriteDatasetJson(output);
        fvg::Json summary;
        summary["dataset"] = fs::absolute(input.root).string();
        summary["views"] = views;
        summary["options"] = {{"threshold", fvg::ToString(options.threshold_mode)},
                              {"threshold_value", options.threshold},
                              {"invert", options.invert},
                              {"dilate", options.dilate_iterations},
                              {"erode", options.erode_iterations},
                              {"kernel", options.kernel_size},
                              {"min_area", options.min_blob_area},
                              {"fill_holes", options.fill_holes},
                              {"keep_largest_blob", options.keep_largest_blob},
                              {"from_images", from_images},
                              {"clean_masks", clean_masks}};
        summary["time_ms"] = watch.ElapsedMs();
        fvg::WriteSummary(out_root, "fvg-silhouettes", summary);
        fvg::LogInfo("wrote " + std::to_string(input.views.size()) + " masks to " + (fs::path(out_dir) / "masks").string());
      });
}
