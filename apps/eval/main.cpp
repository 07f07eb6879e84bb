// fvg-eval: runs reconstruction methods on datasets (in-process, same run) and ranks them by
// accuracy and speed: metrics.csv, metrics.json, report.html (+ figures/), summary.json.
#include <filesystem>
#include <sstream>

#include "fvg/app/app.h"
#include "fvg/core/error.h"
#include "fvg/core/progress.h"
#include "fvg/eval/evaluation.h"
#include "fvg/methods/method_flags.h"
#include "fvg/recon/visual_hull_test.h"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  std::vector<std::string> datasets, external_results;
  std::vector<double> fscore_tau_mm{1.0, 2.0, 5.0};
  fvg::EvalOptions options;
  bool no_grasp = !options.grasp;
  fvg::MethodFlags method_flags;
  std::string methods, out, outside = fvg::ToString(options.outside_image),
              table_plane = fvg::ToString(options.table_plane);
  for (const std::string& m : options.methods) methods += (methods.empty() ? "" : ",") + m;
  std::ostringstream command;
  for (int i = 0; i < argc; ++i) command << (i ? " " : "") << argv[i];
  return fvg::RunApp(
      "fvg-eval",
      "Compares reconstruction methods on one or more datasets (with masks): distances to the ground-truth mesh, "
      "volume IoU, normal error, held-out silhouette IoU, distance of the sphere points to the exact hull, time and memory.",
      argc, argv,
      [&](CLI::App& app) {
        app.add_option("--dataset", datasets, "Dataset folder with masks (repeatable)")->required();
        std::string names;
        for (const std::string& name : fvg::ReconstructorNames()) names += (names.empty() ? "" : ", ") + name;
        app.add_option("--methods", methods, "Comma-separated: " + names)->capture_default_str();
        app.add_option("--out", out, "Output folder")->required();
        app.add_option("--folds", options.folds, "k of the k-fold held-out silhouette IoU (0 = off)")->capture_default_str();
        app.add_flag("--kfold-exact-hull", options.kfold_slow,
                     "Also run the k-fold silhouette IoU for the slow methods (exact-hull: k more hulls)");
        app.add_option("--samples", options.compare.samples, "Surface samples per side")
            ->check(fvg::WithinLimit(10, fvg::limits::kSamples))->capture_default_str();
        app.add_option("--iou-samples", options.compare.iou_samples, "Monte-Carlo points for volume IoU")
            ->check(fvg::WithinLimit(10, fvg::limits::kSamples))->capture_default_str();
        fvg::AddOutsideImageOption(app, outside);
        fvg::AddTablePlaneOption(app, table_plane);
        app.add_flag("--true-poses", options.use_true_poses, "Reconstruct with cam_from_world_true where present");
        app.add_flag("--no-grasp", no_grasp,
                     "Do not plan a grasp on the sphere methods' surfaces (and score it on the ground truth)");
        app.add_option("--result", external_results,
                       "NAME=PATH: also score a mesh or point cloud made by another tool (PLY/OBJ/OFF/STL; "
                       "repeatable; needs a single --dataset)");
        app.add_option("--fscore-tau", fscore_tau_mm, "F-score distances (mm)")->capture_default_str()->delimiter(',');
        method_flags.Add(app);  // every registered method's options (--ns, --threads, --voxel-resolution, ...)
      },
      [&] {
        std::vector<std::pair<std::string, std::string>> externals;
        fvg::ParseOptionValues([&] {
          options.methods = fvg::ParseMethodList(methods);
          options.grasp = !no_grasp;
          options.method_options = method_flags.Values();
          options.outside_image = fvg::ParseOutsideImagePolicy(outside);
          options.table_plane = fvg::ParseTablePlaneChoice(table_plane);
          options.fscore_tau_m.clear();
          for (const double tau : fscore_tau_mm) options.fscore_tau_m.push_back(tau / 1000.0);
          for (const std::string& spec : external_results) {
            const auto eq = spec.find('=');
            fvg::Require(eq != std::string::npos && eq > 0 && eq + 1 < spec.size(),
                         "--result " + spec + ": expected NAME=PATH");
            externals.emplace_back(spec.substr(0, eq), spec.substr(eq + 1));
          }
          fvg::Require(externals.empty() || datasets.size() == 1, "--result needs exactly one --dataset");
          std::string why;
          fvg::Require(options.Check(&why), "options: ", why);
        });
        // Read first: a result that cannot be read is an error of the command, not a row.
        std::vector<fvg::Reconstruction> external;
        for (const auto& [name, path] : externals) external.push_back(fvg::LoadExternalResult(name, path));
        const fs::path dir = fvg::OpenOutputFolder(out);  // --out changes only on success
        std::vector<std::unique_ptr<fvg::EvalInputs>> inputs;
        std::vector<fvg::EvalInputs*> input_ptrs;
        std::vector<fvg::MethodEvaluation> results;
        // A dataset that cannot be loaded, or a method that fails on it, gives error rows (status
        // "error" + message) and the run goes on; only when every row failed is it an error (exit 1, nothing written).
        for (const std::string& d : datasets) {
          fvg::LogInfo("dataset " + d);
          std::vector<fvg::MethodEvaluation> rows;
          try {
            auto loaded = std::make_unique<fvg::EvalInputs>(fvg::LoadEvalInputs(d, options));
            rows = fvg::EvaluateDataset(*loaded, options);
            for (const auto& result : external) {
              try {
                rows.push_back(fvg::EvaluateResult(*loaded, result, options));
              } catch (const std::exception& e) {
                fvg::EvalOptions one = options;
                one.methods = {result.method};
                rows.push_back(fvg::ErrorRows(loaded->name, one, e.what()).front());
              }
            }
            inputs.push_back(std::move(loaded));
            input_ptrs.push_back(inputs.back().get());
          } catch (const std::exception& e) {
            std::string name = fs::path(d).lexically_normal().filename().string();
            if (name.empty()) name = fs::path(d).lexically_normal().parent_path().filename().string();
            fvg::LogInfo("dataset " + d + " failed: " + e.what());
            rows = fvg::ErrorRows(name, options, e.what());
          }
          for (auto& r : rows) {
            const bool ok = r.result.status == fvg::ReconstructionStatus::kOk;
            fvg::LogInfo(r.dataset + " / " + r.method + ": " + fvg::ToString(r.result.status) + ", " +
                         std::to_string(r.result.time_ms) + " ms" + (ok ? "" : " (" + r.result.message + ")"));
            results.push_back(std::move(r));
          }
        }
        std::size_t errors = 0;
        for (const auto& r : results) errors += r.result.status == fvg::ReconstructionStatus::kError;
        // Nothing worked: a plain failure (one line naming the first failure), no outputs.
        fvg::Require(!results.empty(), "nothing to evaluate (no dataset or method)");
        if (errors == results.size())
          throw fvg::Error("every dataset/method failed (" + std::to_string(errors) +
                           " error rows); first: " + results.front().result.message);
        fvg::WriteEvaluationReport(dir, input_ptrs, results, command.str());
        fvg::Json summary;
        summary["datasets"] = datasets;
        summary["methods"] = options.methods;
        summary["external_results"] = external_results;
        summary["rows"] = results.size();
        summary["error_rows"] = errors;
        summary["metrics_csv"] = "metrics.csv";
        summary["metrics_json"] = "metrics.json";
        summary["report"] = "report.html";
        fvg::WriteSummary(dir, "fvg-eval", summary);
      });
}
