#pragma once
// The silhouettes of a whole dataset (stage 2 across views), as fvg-silhouettes and the
// end-to-end pipeline compute them:
//  1. views with a mask keep it (cleaned on request), the others are thresholded from their
//     images (ExtractSilhouette); with the relative cleaning, the object's scale is the median
//     over the thresholded views of their blobs' equivalent radius, so closing and margin are
//     the same for every view of the object;
//  2. large holes of thresholded views stay only where another view sees through the same place
//     (ResolveHoles);
//  3. silhouette consistency (CheckSilhouetteConsistency): every view's coverage by the other
//     views' hull, suspect views named, and kept, dropped or repaired as asked.
// Steps 2-3 need a bounding sphere (PrepareSphereSetup on the new masks); when there is none
// they are skipped and `notes` says why.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "fvg/io/dataset.h"
#include "fvg/recon/silhouette_consistency.h"
#include "fvg/recon/sphere_setup.h"
#include "fvg/silhouette/silhouette.h"

namespace fvg {

enum class SuspectAction { kKeep, kDrop, kRepair };
// "keep" | "drop" | "repair"; throws fvg::Error otherwise.
SuspectAction ParseSuspectAction(const std::string& text);
std::string ToString(SuspectAction action);

enum class HoleMode {
  kAcrossViews,  // large holes kept where another view confirms them (default)
  kKeep,         // every large hole kept
};
// "across-views" | "keep"; throws fvg::Error otherwise.
HoleMode ParseHoleMode(const std::string& text);
std::string ToString(HoleMode mode);

struct DatasetSilhouetteOptions {
  SilhouetteOptions image;      // thresholding and cleaning of the views taken from their images
  bool from_images = false;     // threshold the images even where the dataset has masks
  bool clean_masks = false;     // apply image's cleaning to the dataset's own masks too
  bool dataset_scale = true;    // image.object_scale_px == 0: the median over the views
  HoleMode holes = HoleMode::kAcrossViews;
  bool consistency = true;
  ConsistencyOptions consistency_options;
  SuspectAction suspects = SuspectAction::kKeep;
  SphereSetupOptions setup;     // poses, outside-image policy, known sphere (for steps 2-3)
  bool progress = true;
  bool Check(std::string* why = nullptr) const;
};

struct DatasetSilhouettes {
  std::vector<Silhouette> silhouettes;  // per view of the dataset (after holes and repairs)
  std::vector<std::string> sources;     // "mask" | "image"
  std::vector<std::filesystem::path> files;
  double object_scale_px = 0.0;         // the scale the relative cleaning used (0: per view)
  std::optional<HoleResolution> holes;
  std::optional<SilhouetteConsistency> consistency;
  std::vector<std::size_t> dropped;     // views left out (SuspectAction::kDrop)
  std::vector<std::size_t> repaired;    // views whose masks were repaired
  std::vector<std::string> notes;       // steps skipped and why
  double time_ms = 0.0;
};

// Throws fvg::Error (naming the file) for unreadable images/masks, sizes that do not fit the
// camera, and empty silhouettes.
DatasetSilhouettes ComputeDatasetSilhouettes(const Dataset& dataset, const DatasetSilhouetteOptions& options = {});

// Suspect views of `consistency` dropped from, or repaired in, (cameras, masks, names) as
// `action` says. Returns the indices acted on.
std::vector<std::size_t> ApplySuspectAction(const SilhouetteConsistency& consistency, SuspectAction action,
                                            std::vector<Camera>* cameras, std::vector<cv::Mat>* masks,
                                            std::vector<std::string>* names);

// One line per suspect view, e.g. for stderr: "view 'dinoSR0006': its mask misses ...".
std::vector<std::string> SuspectLines(const SilhouetteConsistency& consistency);

}  // namespace fvg
