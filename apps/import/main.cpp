// fvg-import: converts a calibrated photo set into the native dataset folder (docs/import.md).
#include <map>

#include "fvg/app/app.h"
#include "fvg/core/error.h"
#include "fvg/core/progress.h"
#include "fvg/import/import.h"

int main(int argc, char** argv) {
  fvg::ImportOptions options;
  std::string format;
  return fvg::RunApp(
      "fvg-import",
      "Convert a calibrated photo set (Middlebury *_par.txt, DTU/IDR cameras_sphere.npz, NeRF "
      "transforms_*.json, COLMAP text model, 3x4 projection matrices) into a dataset folder: "
      "images/, masks/ (0/255 PNG), dataset.json (written last). See docs/import.md.",
      argc, argv,
      [&](CLI::App& app) {
        app.add_option("--format", format, "middlebury | dtu-npz | nerf | colmap | p-matrices")
            ->required()
            ->check(CLI::IsMember({"middlebury", "dtu-npz", "nerf", "colmap", "p-matrices"}));
        app.add_option("--input", options.input,
                       "Source: folder (or its camera file: *_par.txt, cameras_sphere.npz, "
                       "transforms_*.json, COLMAP model folder, P-matrix folder or list file)")
            ->required();
        app.add_option("--out", options.out_dir, "Output dataset folder")->required();
        app.add_option("--mask-dir", options.mask_dir,
                       "Masks NAME.png or NAME (colmap, p-matrices; overrides DTU's mask/)");
        app.add_option("--image-dir", options.image_dir,
                       "Image folder (colmap, p-matrices; default: searched beside the input)");
        app.add_option("--max-views", options.max_views, "Import only the first N views (0 = all)")
            ->check(CLI::NonNegativeNumber);
        app.add_option("--image-scale", options.scale, "Downscale images, masks and intrinsics by this factor (0,1]")
            ->check(CLI::Range(1e-6, 1.0));
        app.add_option("--world-scale", options.world_scale,
                       "Metres per source unit (0 = default: 0.001 for dtu-npz, which is in mm; 1 otherwise)")
            ->check(CLI::NonNegativeNumber);
        app.add_option("--images", options.dtu_images,
                       "DTU: image sub-folder (default image_half_jpg, 800x600: K is halved and the "
                       "1600x1200 masks are downscaled to match)");
        app.add_option("--split", options.nerf_split, "NeRF: split when --input is a folder (transforms_<split>.json)");
        app.add_option("--alpha-threshold", options.alpha_threshold,
                       "NeRF: object where alpha >= this (1..255)")
            ->check(CLI::Range(1, 255));
      },
      [&] {
        options.format = fvg::ParseImportFormat(format);
        std::string why;
        fvg::RequireOption(options.Check(&why), "", why);
        // Everything goes into the output transaction's folder; --out changes only on success.
        const std::filesystem::path out = options.out_dir;
        options.out_dir = fvg::OpenOutputFolder(out);
        const fvg::ImportSummary summary = fvg::ImportDataset(options);
        fvg::Json json = summary.ToJson();
        json["dataset"] = (out / "dataset.json").string();
        fvg::WriteSummary(options.out_dir, "fvg-import", json);
        fvg::LogInfo("imported " + std::to_string(summary.views) + " views (" +
                     std::to_string(summary.views_with_mask) + " with masks, " +
                     std::to_string(summary.masks_touching_border) + " touching the border) into " +
                     (out / "dataset.json").string() + " in " + std::to_string(static_cast<int>(summary.time_ms)) + " ms");
      });
}
