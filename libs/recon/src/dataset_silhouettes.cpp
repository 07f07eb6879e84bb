#include "fvg/recon/dataset_silhouettes.h"

#include <algorithm>
#include <sstream>

#include "fvg/core/error.h"
#include "fvg/core/parallel.h"
#include "fvg/core/progress.h"
#include "fvg/io/image_io.h"

namespace fvg {

namespace fs = std::filesystem;

SuspectAction ParseSuspectAction(const std::string& text) {
  if (text == "keep") return SuspectAction::kKeep;
  if (text == "drop") return SuspectAction::kDrop;
  if (text == "repair") return SuspectAction::kRepair;
  throw Error("unknown action for suspect views '" + text + "' (expected keep, drop or repair)");
}

std::string ToString(SuspectAction action) {
  switch (action) {
    case SuspectAction::kKeep: return "keep";
    case SuspectAction::kDrop: return "drop";
    case SuspectAction::kRepair: return "repair";
  }
  return "?";
}

HoleMode ParseHoleMode(const std::string& text) {
  if (text == "across-views") return HoleMode::kAcrossViews;
  if (text == "keep") return HoleMode::kKeep;
  throw Error("unknown mode for large holes '" + text + "' (expected across-views or keep)");
}

std::string ToString(HoleMode mode) {
  switch (mode) {
    case HoleMode::kAcrossViews: return "across-views";
    case HoleMode::kKeep: return "keep";
  }
  return "?";
}

bool DatasetSilhouetteOptions::Check(std::string* why) const {
  return image.Check(why) && consistency_options.Check(why) && setup.Check(why);
}

std::vector<std::size_t> ApplySuspectAction(const SilhouetteConsistency& consistency, SuspectAction action,
                                            std::vector<Camera>* cameras, std::vector<cv::Mat>* masks,
                                            std::vector<std::string>* names) {
  std::vector<std::size_t> acted;
  if (action == SuspectAction::kKeep || consistency.suspects.empty()) return acted;
  if (action == SuspectAction::kRepair) {
    for (std::size_t v : consistency.suspects) {
      Require(!(*cameras)[v].intrinsics.HasDistortion(),
              "view '" + (*names)[v] + "': repairing the mask of a camera with distortion is not supported (use drop)");
      (*masks)[v] = RepairedMask(consistency, v, (*masks)[v]);
      acted.push_back(v);
    }
    return acted;
  }
  Require(cameras->size() - consistency.suspects.size() >= 2,
          "dropping the " + std::to_string(consistency.suspects.size()) + " suspect views would leave fewer than two");
  std::vector<Camera> c;
  std::vector<cv::Mat> m;
  std::vector<std::string> n;
  for (std::size_t v = 0; v < cameras->size(); ++v) {
    if (std::find(consistency.suspects.begin(), consistency.suspects.end(), v) != consistency.suspects.end()) {
      acted.push_back(v);
      continue;
    }
    c.push_back((*cameras)[v]);
    m.push_back((*masks)[v]);
    n.push_back((*names)[v]);
  }
  *cameras = std::move(c);
  *masks = std::move(m);
  *names = std::move(n);
  return acted;
}

std::vector<std::string> SuspectLines(const SilhouetteConsistency& consistency) {
  std::vector<std::string> lines;
  for (std::size_t v : consistency.suspects)
    lines.push_back("suspect silhouette: view '" + consistency.views[v].name + "': " + consistency.views[v].reason);
  return lines;
}

DatasetSilhouettes ComputeDatasetSilhouettes(const Dataset& dataset, const DatasetSilhouetteOptions& options) {
  std::string why;
  Require(options.Check(&why), "silhouette options: ", why);
  const Stopwatch watch;
  const std::size_t n = dataset.views.size();
  DatasetSilhouettes out;
  out.silhouettes.resize(n);
  out.sources.resize(n);
  out.files.resize(n);
  auto read_image = [&](std::size_t i) {
    const DatasetView& view = dataset.views[i];
    const fs::path file = dataset.ImagePath(i);
    const cv::Mat image = ReadImageUnchanged(file);
    Require(image.cols == view.camera.width && image.rows == view.camera.height,
            file.string() + ": image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                " but the camera of view '" + view.name + "' is " + std::to_string(view.camera.width) + "x" +
                std::to_string(view.camera.height));
    return image;
  };
  std::vector<std::size_t> from_image;
  for (std::size_t i = 0; i < n; ++i) {
    if (dataset.HasMask(i) && !options.from_images) {
      out.sources[i] = "mask";
      out.files[i] = dataset.MaskPath(i);
    } else {
      out.sources[i] = "image";
      out.files[i] = dataset.ImagePath(i);
      from_image.push_back(i);
    }
  }
  SilhouetteOptions image_options = options.image;
  const bool relative = image_options.closing_fraction > 0 || image_options.margin_fraction > 0;
  Progress progress("silhouettes", n + (relative && options.dataset_scale ? from_image.size() : 0), options.progress,
                    "images");
  std::size_t done = 0;
  if (relative && options.dataset_scale && image_options.object_scale_px == 0 && from_image.size() > 1) {
    // The object's scale over the views: threshold and blobs only.
    SilhouetteOptions measure = image_options;
    measure.closing_fraction = measure.margin_fraction = measure.small_hole_fraction = 0;
    measure.fill_holes = false;
    std::vector<double> view_scales(from_image.size(), 0.0);
    ForEachInParallel(from_image.size(), [&](std::size_t k) {
      view_scales[k] = ExtractSilhouette(read_image(from_image[k]), measure).object_scale_px;
    });
    done += from_image.size();
    progress.Step(done, "object scale");
    std::vector<double> scales;
    for (double scale : view_scales)
      if (scale > 0) scales.push_back(scale);
    if (!scales.empty()) {
      std::nth_element(scales.begin(), scales.begin() + scales.size() / 2, scales.end());
      image_options.object_scale_px = scales[scales.size() / 2];
      out.object_scale_px = image_options.object_scale_px;
    }
  } else if (image_options.object_scale_px > 0) {
    out.object_scale_px = image_options.object_scale_px;
  }
  ForEachInParallel(n, [&](std::size_t i) {
    Silhouette s;
    if (out.sources[i] == "mask") {
      s = AnalyzeMask(ReadViewMask(dataset, i), options.clean_masks ? image_options : SilhouetteOptions::NoCleaning());
    } else {
      s = ExtractSilhouette(read_image(i), image_options);
    }
    Require(!s.empty(), out.files[i].string() + ": empty silhouette (no object blob of at least " +
                            std::to_string(static_cast<int>(image_options.min_blob_area)) +
                            " px); try another --threshold or --invert");
    out.silhouettes[i] = std::move(s);
  });
  done += n;
  progress.Step(done);
  progress.Done();

  const bool large_holes = options.holes == HoleMode::kAcrossViews && !from_image.empty();
  if (!large_holes && !options.consistency) {
    out.time_ms = watch.ElapsedMs();
    return out;
  }
  std::vector<Camera> cameras = options.setup.use_true_poses ? dataset.TrueCameras() : dataset.GivenCameras();
  std::vector<cv::Mat> masks;
  std::vector<std::string> names;
  for (std::size_t i = 0; i < n; ++i) {
    masks.push_back(out.silhouettes[i].mask);
    names.push_back(dataset.views[i].name);
  }
  SphereSetupOptions setup_options = options.setup;
  setup_options.center = CenterChoice::kCentroidRays;  // only the sphere is needed here
  if (!setup_options.known_sphere) setup_options.known_sphere = DatasetSphere(dataset);
  std::optional<SphereSetup> setup;
  try {
    setup = PrepareSphereSetup(cameras, masks, names, setup_options);
  } catch (const Error& e) {
    out.notes.push_back(std::string("holes across views and consistency skipped: no bounding sphere: ") + e.what());
  }
  if (setup && large_holes) {
    std::vector<std::uint8_t> examine(n, 0);
    for (std::size_t i : from_image) examine[i] = 1;
    out.holes = ResolveHoles(cameras, masks, setup->sphere.center, setup->sphere.radius, setup_options.hull,
                             options.consistency_options, 1, examine);
    for (std::size_t i : from_image) {
      if (out.holes->holes_filled[i] == 0) continue;
      masks[i] = out.holes->masks[i];
      Silhouette refreshed = AnalyzeMask(masks[i], SilhouetteOptions::NoCleaning());
      Silhouette& s = out.silhouettes[i];
      refreshed.threshold_high = s.threshold_high;
      refreshed.threshold_low = s.threshold_low;
      refreshed.background_bgr = s.background_bgr;
      refreshed.object_scale_px = s.object_scale_px;
      refreshed.closing_radius_px = s.closing_radius_px;
      refreshed.margin_px = s.margin_px;
      refreshed.blobs_kept = s.blobs_kept;
      refreshed.holes_filled = s.holes_filled + out.holes->holes_filled[i];
      s = std::move(refreshed);
    }
  }
  if (setup && options.consistency) {
    out.consistency = CheckSilhouetteConsistency(cameras, masks, names, setup->sphere.center, setup->sphere.radius,
                                                 setup_options.hull, options.consistency_options);
    if (options.suspects == SuspectAction::kRepair) {
      std::vector<std::string> unused_names = names;
      std::vector<Camera> unused_cameras = cameras;
      out.repaired = ApplySuspectAction(*out.consistency, SuspectAction::kRepair, &unused_cameras, &masks, &unused_names);
      for (std::size_t v : out.repaired) out.silhouettes[v] = AnalyzeMask(masks[v], SilhouetteOptions::NoCleaning());
    } else if (options.suspects == SuspectAction::kDrop) {
      out.dropped = out.consistency->suspects;
      Require(n - out.dropped.size() >= 2, "dropping the " + std::to_string(out.dropped.size()) +
                                               " suspect views would leave fewer than two");
    }
  }
  out.time_ms = watch.ElapsedMs();
  return out;
}

}  // namespace fvg
