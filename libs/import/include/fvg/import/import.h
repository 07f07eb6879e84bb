#pragma once
// fvg-import: converts calibrated photo sets (Middlebury, DTU/IDR npz, NeRF-synthetic, COLMAP
// text models, plain 3x4 projection matrices) into the native dataset folder (fvg/io/dataset.h).
//
// An import runs in two phases. (1) Planning reads and checks every text/npz/JSON input and that
// every image and mask file exists, without touching the output folder. (2) Writing reads each
// image and mask, checks their sizes, converts or copies them into DIR/images and DIR/masks
// (each file atomically) and writes DIR/dataset.json LAST. A failure in either phase throws one
// fvg::Error naming the file (and line) and leaves no dataset.json behind (a stale one from an
// earlier import is removed before phase 2; the files phase 2 wrote are removed again).
#include <filesystem>
#include <string>

#include "fvg/core/json.h"
#include "fvg/io/dataset.h"

namespace fvg {

enum class ImportFormat { kMiddlebury, kDtuNpz, kNerf, kColmap, kPMatrices };

// "middlebury", "dtu-npz", "nerf", "colmap", "p-matrices"; throws fvg::Error for other names.
ImportFormat ParseImportFormat(const std::string& name);
std::string ImportFormatName(ImportFormat format);

struct ImportOptions {
  ImportFormat format = ImportFormat::kMiddlebury;
  // middlebury: folder with *_par.txt (or the file); dtu-npz: folder with cameras_sphere.npz
  // (or the .npz); nerf: folder with transforms_<split>.json (or the .json); colmap: folder
  // with cameras.txt + images.txt; p-matrices: folder of NAME.txt/NAME.P files or one list file.
  std::filesystem::path input;
  std::filesystem::path out_dir;
  // colmap / p-matrices (and an override for dtu-npz): masks NAME.png or NAME in this folder.
  std::filesystem::path mask_dir;
  // colmap / p-matrices: folder of the images (default: searched beside the input).
  std::filesystem::path image_dir;
  int max_views = 0;       // import only the first N views (0 = all)
  double scale = 1.0;      // downscale factor for images, masks and intrinsics, in (0, 1]
  std::string dtu_images = "image_half_jpg";  // dtu-npz: image sub-folder of the input
  std::string nerf_split = "train";           // nerf: transforms_<split>.json when input is a folder
  // Metres per source world unit: translations (and DTU's scale_mat) are multiplied by it, as the
  // dataset folder is in metres. 0 = the format's default: 0.001 for dtu-npz (DTU is in mm),
  // 1 for the others (Middlebury is in metres; NeRF/COLMAP/P scenes have arbitrary units).
  double world_scale = 0;
  double ResolvedWorldScale() const;
  int alpha_threshold = 128;  // nerf: a pixel is object when alpha >= threshold (1..255)
  bool progress = true;

  bool Check(std::string* why) const;
};

struct ImportSummary {
  std::string format;
  std::filesystem::path input;
  std::filesystem::path dataset_json;
  int views = 0;
  int views_with_mask = 0;
  int masks_touching_border = 0;  // masks with object pixels on the image border (object leaves the frame)
  int images_copied = 0;          // copied byte for byte
  int images_converted = 0;       // decoded and re-encoded (scaling, alpha removal, other formats)
  double plan_ms = 0;
  double write_ms = 0;
  double time_ms = 0;

  Json ToJson() const;
};

// Runs both phases; fills `dataset` (root = out_dir) when given. Throws fvg::Error.
ImportSummary ImportDataset(const ImportOptions& options, Dataset* dataset = nullptr);

}  // namespace fvg
