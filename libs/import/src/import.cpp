// Phase 2 of an import: images and masks into the dataset folder, dataset.json last.
#include "fvg/import/import.h"

#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "fvg/core/demand.h"
#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/core/limits.h"
#include "fvg/core/progress.h"
#include "fvg/io/image_io.h"
#include "plan.h"

namespace fvg {

namespace fs = std::filesystem;
using namespace import_detail;

ImportFormat ParseImportFormat(const std::string& name) {
  if (name == "middlebury") return ImportFormat::kMiddlebury;
  if (name == "dtu-npz") return ImportFormat::kDtuNpz;
  if (name == "nerf") return ImportFormat::kNerf;
  if (name == "colmap") return ImportFormat::kColmap;
  if (name == "p-matrices") return ImportFormat::kPMatrices;
  throw Error("unknown import format '" + name + "' (middlebury, dtu-npz, nerf, colmap, p-matrices)");
}

std::string ImportFormatName(ImportFormat format) {
  switch (format) {
    case ImportFormat::kMiddlebury: return "middlebury";
    case ImportFormat::kDtuNpz: return "dtu-npz";
    case ImportFormat::kNerf: return "nerf";
    case ImportFormat::kColmap: return "colmap";
    case ImportFormat::kPMatrices: return "p-matrices";
  }
  return "unknown";
}

bool ImportOptions::Check(std::string* why) const {
  const auto fail = [&](const std::string& msg) {
    if (why) *why = msg;
    return false;
  };
  if (input.empty()) return fail("no input given (--input)");
  if (out_dir.empty()) return fail("no output folder given (--out)");
  if (!(scale > 0 && scale <= 1)) return fail("--scale must be in (0, 1] (images are only downscaled)");
  if (max_views < 0) return fail("--max-views must be >= 0 (0 = all)");
  if (alpha_threshold < 1 || alpha_threshold > 255) return fail("--alpha-threshold must be in 1..255");
  if (!(world_scale >= 0) || !std::isfinite(world_scale)) return fail("--world-scale must be positive (0 = format default)");
  if (dtu_images.empty()) return fail("--images must name the DTU image folder");
  return true;
}

double ImportOptions::ResolvedWorldScale() const {
  if (world_scale > 0) return world_scale;
  return format == ImportFormat::kDtuNpz ? 0.001 : 1.0;
}

namespace {

// Area-average downscaling, then >= 128 is object: a pixel of the small mask is object when
// at least half of the area it covers is.
cv::Mat ResizeMask(const cv::Mat& mask, int width, int height) {
  if (mask.cols == width && mask.rows == height) return mask;
  cv::Mat resized, out;
  cv::resize(mask, resized, cv::Size(width, height), 0, 0, cv::INTER_AREA);
  cv::compare(resized, 127, out, cv::CMP_GT);
  return out;
}

bool TouchesBorder(const cv::Mat& mask) {
  return cv::countNonZero(mask.row(0)) > 0 || cv::countNonZero(mask.row(mask.rows - 1)) > 0 ||
         cv::countNonZero(mask.col(0)) > 0 || cv::countNonZero(mask.col(mask.cols - 1)) > 0;
}

std::string LowerExtension(const fs::path& p) {
  std::string ext = p.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

std::string SizeString(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

struct ViewResult {
  DatasetView view;
  bool copied = false;
  bool touches_border = false;
};

class Writer {
 public:
  Writer(const ImportOptions& options) : options_(options) {}

  ViewResult Write(const PlannedView& planned) {
    ViewResult result;
    DatasetView& view = result.view;
    view.name = planned.name;
    view.cam_from_world = planned.cam_from_world;
    view.extra = planned.extra;

    cv::Mat image;
    try {
      image = ReadImageAnyDepth(planned.image);
    } catch (const Error& e) {
      throw Error(std::string(e.what()) + " (view from " + planned.origin + ")");
    }
    const int width = image.cols, height = image.rows;
    CameraIntrinsics camera = planned.make_camera(width, height);

    cv::Mat mask;
    if (planned.mask_source == MaskSource::kFile) {
      mask = ReadMask(planned.mask);
      const bool image_size = mask.cols == width && mask.rows == height;
      const bool calibration_size = planned.mask_calibration_width > 0 && mask.cols == planned.mask_calibration_width &&
                                    mask.rows == planned.mask_calibration_height;
      if (!image_size && !calibration_size)
        throw Error(PathString(planned.mask) + ": mask is " + SizeString(mask.cols, mask.rows) + " but the image " +
                    PathString(planned.image) + " is " + SizeString(width, height) + " (view from " + planned.origin + ")");
      mask = ResizeMask(mask, width, height);
    } else if (planned.mask_source == MaskSource::kAlpha && (image.channels() == 4 || image.channels() == 2)) {
      cv::Mat alpha;
      cv::extractChannel(image, alpha, image.channels() - 1);
      if (alpha.depth() != CV_8U) alpha.convertTo(alpha, CV_8U, alpha.depth() == CV_16U ? 1.0 / 257.0 : 255.0);
      cv::compare(alpha, options_.alpha_threshold - 1, mask, cv::CMP_GT);  // alpha >= threshold
    }

    const std::string ext = LowerExtension(planned.image);
    const bool keep_file = options_.scale == 1.0 && image.depth() == CV_8U &&
                           (image.channels() == 1 || image.channels() == 3) &&
                           (ext == ".png" || ext == ".jpg" || ext == ".jpeg");
    if (!keep_file) {
      // Plain 8-bit BGR (or grey): alpha is composited over black (the mask keeps it).
      if (image.depth() != CV_8U) image.convertTo(image, CV_8U, image.depth() == CV_16U ? 1.0 / 257.0 : 255.0);
      if (image.channels() == 4) {
        cv::Mat bgr, alpha, alpha3;
        cv::cvtColor(image, bgr, cv::COLOR_BGRA2BGR);
        cv::extractChannel(image, alpha, 3);
        cv::cvtColor(alpha, alpha3, cv::COLOR_GRAY2BGR);
        cv::multiply(bgr, alpha3, image, 1.0 / 255.0);
      } else if (image.channels() == 2) {
        cv::Mat grey, alpha;
        cv::extractChannel(image, grey, 0);
        cv::extractChannel(image, alpha, 1);
        cv::multiply(grey, alpha, image, 1.0 / 255.0);
      }
      if (options_.scale != 1.0) {
        const int w = std::max(1, static_cast<int>(std::lround(width * options_.scale)));
        const int h = std::max(1, static_cast<int>(std::lround(height * options_.scale)));
        cv::resize(image, image, cv::Size(w, h), 0, 0, cv::INTER_AREA);
        if (!mask.empty()) mask = ResizeMask(mask, w, h);
        // Per-axis factors (the rounded size may differ slightly from scale * size); pixel
        // centres map as x_new + 0.5 = factor * (x_old + 0.5).
        const double sx = static_cast<double>(w) / width, sy = static_cast<double>(h) / height;
        camera.fx *= sx;
        camera.fy *= sy;
        camera.cx = (camera.cx + 0.5) * sx - 0.5;
        camera.cy = (camera.cy + 0.5) * sy - 0.5;
        camera.width = w;
        camera.height = h;
      }
    }
    std::string why;
    if (!camera.IsValid(&why)) throw Error(planned.origin + ": camera: " + why);
    if (!view.cam_from_world.IsValid(&why)) throw Error(planned.origin + ": pose: " + why);
    view.camera = camera;

    const std::string image_ext = keep_file ? (ext == ".jpeg" ? ".jpg" : ext) : ".png";
    view.image = "images/" + view.name + image_ext;
    const fs::path image_out = options_.out_dir / view.image;
    RefuseSource(planned.image, image_out);
    if (keep_file) {
      WriteAtomically(image_out, [&](const fs::path& tmp) { fs::copy_file(planned.image, tmp, fs::copy_options::overwrite_existing); });
      result.copied = true;
    } else {
      WriteImageAtomic(image_out, image);
    }
    Record(image_out);
    if (!mask.empty()) {
      view.mask = "masks/" + view.name + ".png";
      const fs::path mask_out = options_.out_dir / view.mask;
      if (!planned.mask.empty()) RefuseSource(planned.mask, mask_out);
      WriteImageAtomic(mask_out, mask);
      Record(mask_out);
      result.touches_border = TouchesBorder(mask);
      view.extra["mask_touches_border"] = result.touches_border;
    }
    return result;
  }

  void RemoveWritten() {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& p : written_) {
      std::error_code ec;
      fs::remove(p, ec);
    }
    written_.clear();
  }

 private:
  void Record(const fs::path& p) {
    std::lock_guard<std::mutex> lock(mutex_);
    written_.push_back(p);
  }
  static void RefuseSource(const fs::path& source, const fs::path& destination) {
    std::error_code ec;
    if (fs::exists(destination, ec) && fs::equivalent(source, destination, ec))
      throw Error(PathString(destination) + ": is the source file itself; choose another --out folder");
  }

  const ImportOptions& options_;
  std::mutex mutex_;
  std::vector<fs::path> written_;
};

ImportPlan Plan(const ImportOptions& options) {
  switch (options.format) {
    case ImportFormat::kMiddlebury: return PlanMiddlebury(options);
    case ImportFormat::kDtuNpz: return PlanDtuNpz(options);
    case ImportFormat::kNerf: return PlanNerf(options);
    case ImportFormat::kColmap: return PlanColmap(options);
    case ImportFormat::kPMatrices: return PlanPMatrices(options);
  }
  FVG_DEMAND(false, "ImportFormat " + std::to_string(static_cast<int>(options.format)) + " has no reader");
}

}  // namespace

ImportSummary ImportDataset(const ImportOptions& options, Dataset* dataset_out) {
  std::string why;
  if (!options.Check(&why)) throw Error(why);
  const Stopwatch total;
  ImportSummary summary;
  summary.format = ImportFormatName(options.format);
  summary.input = options.input;

  // Phase 1: parse and check every input; the output folder is not touched.
  ImportPlan plan = NameFailures(PathString(options.input), [&] { return Plan(options); });
  if (!limits::kViews.Allows(static_cast<double>(plan.views.size())))
    throw Error(PathString(options.input) + ": " + limits::kViews.Message(static_cast<double>(plan.views.size())));
  if (plan.views.empty()) throw Error(PathString(options.input) + ": no views to import");
  const double world_scale = options.ResolvedWorldScale();
  for (auto& view : plan.views) view.cam_from_world.translation *= world_scale;
  summary.plan_ms = total.ElapsedMs();

  // Phase 2: a stale dataset.json must not survive a failed re-import.
  const Stopwatch write_watch;
  EnsureDirectory(options.out_dir);
  const fs::path dataset_json = options.out_dir / "dataset.json";
  std::error_code ec;
  fs::remove(dataset_json, ec);
  EnsureDirectory(options.out_dir / "images");
  const bool any_mask = std::any_of(plan.views.begin(), plan.views.end(),
                                    [](const PlannedView& v) { return v.mask_source != MaskSource::kNone; });
  if (any_mask) EnsureDirectory(options.out_dir / "masks");

  Writer writer(options);
  std::vector<ViewResult> results(plan.views.size());
  Progress progress("importing " + summary.format, plan.views.size(), options.progress, "views");
  std::atomic<std::size_t> done{0};
  std::mutex progress_mutex;
  try {
    tbb::parallel_for(std::size_t{0}, plan.views.size(), [&](std::size_t i) {
      results[i] = NameFailures(PathString(plan.views[i].image), [&] { return writer.Write(plan.views[i]); });
      const std::size_t n = ++done;
      std::lock_guard<std::mutex> lock(progress_mutex);
      progress.Step(n, plan.views[i].name);
    });
  } catch (...) {
    writer.RemoveWritten();
    throw;
  }
  progress.Done();

  Dataset dataset;
  dataset.root = options.out_dir;
  for (auto& r : results) {
    summary.views_with_mask += r.view.mask.empty() ? 0 : 1;
    summary.masks_touching_border += r.touches_border ? 1 : 0;
    (r.copied ? summary.images_copied : summary.images_converted)++;
    dataset.views.push_back(std::move(r.view));
  }
  summary.views = static_cast<int>(dataset.views.size());
  Json source = plan.source;
  source["format"] = summary.format;
  source["input"] = fs::absolute(options.input).lexically_normal().string();
  source["scale"] = options.scale;
  source["world_scale"] = world_scale;  // metres per source unit
  if (options.max_views > 0) source["max_views"] = options.max_views;
  dataset.extra["source"] = source;
  try {
    WriteDatasetJson(dataset);  // last: its presence means the import is complete
  } catch (...) {
    writer.RemoveWritten();
    throw;
  }
  summary.dataset_json = dataset_json;
  summary.write_ms = write_watch.ElapsedMs();
  summary.time_ms = total.ElapsedMs();
  if (dataset_out) *dataset_out = std::move(dataset);
  return summary;
}

}  // namespace fvg
