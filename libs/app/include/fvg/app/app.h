#pragma once
// Shared shell for every fvg-<stage> executable: CLI11 parsing (--help exits 0), --quiet,
// one-line errors on stderr ("fvg-x: error: <what>") with a non-zero exit, the transactional
// output folder and the JSON summary every app writes.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "fvg/core/error.h"
#include "fvg/core/json.h"
#include "fvg/core/limits.h"

namespace fvg {

// Runs an app. Every app gets --help, --version, --quiet/-q, --config FILE (TOML/INI, the
// config.toml WriteSummary writes) and a hidden --dump-flags (its options as JSON, for docs/cli.md).
// `configure` adds options to the CLI11 app; `run` does the work and may throw.
// Exit codes: 0 success; 1 runtime error (fvg::Error or any other exception, printed as one
// line); 2 bad command line (a CLI11 parse error or an fvg::UsageError from `run`).
// The output folder opened by OpenOutputFolder() is committed when `run` returns and discarded
// when it throws.
int RunApp(const std::string& name, const std::string& description, int argc, char** argv,
           const std::function<void(CLI::App&)>& configure, const std::function<void()>& run);

// Opens this run's output folder `out` as a transaction (fvg/core/output_folder.h) and returns
// the temporary folder to write into; `out` itself changes only when the run succeeds. Call it
// once per run, after the inputs have been read and checked.
std::filesystem::path OpenOutputFolder(const std::filesystem::path& out);

// Writes DIR/summary.json atomically, adding "app", "version" (project version), "git_commit",
// "command_line" (the full command line, shell-quoted) and "finished_at", and DIR/config.toml
// (WriteResolvedConfig).
void WriteSummary(const std::filesystem::path& out_dir, const std::string& app, Json summary);

// Writes the options of this run as a TOML file that `--config FILE` reads back (the run
// repeated from it is the same run; command-line options override it); options left at their
// defaults are written as comments, so the file shows every value.
void WriteResolvedConfig(const std::filesystem::path& file);

// True with --quiet: no progress lines.
bool Quiet();

// The command line RunApp was given, shell-quoted ("fvg-render --object sphere --out 'a b'").
const std::string& CommandLine();

// Logs a line "[app] message" on stderr unless --quiet.
void LogInfo(const std::string& message);

// Runs the parsing or checking of command-line values (ParseThresholdMode(text), options.Check):
// an fvg::Error it throws is a bad command line, rethrown as fvg::UsageError (exit 2).
template <typename Parse>
decltype(auto) ParseOptionValues(Parse&& parse) {
  try {
    return std::forward<Parse>(parse)();
  } catch (const UsageError&) {
    throw;
  } catch (const Error& e) {
    throw UsageError(e.what());
  }
}

// CLI11 validator for an integer or real option within [low, high] whose upper end is a
// resource limit: the message names the limit's environment variable.
CLI::Validator WithinLimit(double low, const Limit& limit);

// Options several apps share, defined once so that their name, meaning, allowed values and help
// text are the same everywhere; the default is the bound variable's value (the options struct's),
// shown in --help. scripts/cli_table.py checks the apps against each other (docs/cli.md).

// --outside-image ignore|inside|outside: what a projection outside an image means.
CLI::Option* AddOutsideImageOption(CLI::App& app, std::string& policy);
// --threads N: worker threads of `what` (0 = all cores).
CLI::Option* AddThreadsOption(CLI::App& app, int& threads, const std::string& what);
// --center-method deepest|centroid-rays: how the compression centre is found.
CLI::Option* AddCenterMethodOption(CLI::App& app, std::string& method);
// --table-plane auto|on|off: whether the table the object rests on bounds the visual hull.
CLI::Option* AddTablePlaneOption(CLI::App& app, std::string& choice);
// --suspect-views keep|drop|repair.
CLI::Option* AddSuspectViewsOption(CLI::App& app, std::string& action);
// --normal-margin DEG: the normal error a grasp that holds tolerates (WrenchQualityOptions).
CLI::Option* AddNormalMarginOption(CLI::App& app, double& margin_deg);
// --max-cei DEG and --max-eegi DEG: the planner's thresholds Phi_CEI and Phi_EEGI.
void AddGraspThresholdOptions(CLI::App& app, double& max_cei_deg, double& max_eegi_deg);
// --objective NAME: how the planner ranks grasps, one of `names` (fvg::PlannerObjectiveNames()).
CLI::Option* AddObjectiveOption(CLI::App& app, std::string& objective, const std::vector<std::string>& names);
// --friction MU: the friction coefficient of epsilon and force closure.
CLI::Option* AddFrictionOption(CLI::App& app, double& friction);
// --threshold auto|fixed|otsu|colour-key and --threshold-value N (the grey level of fixed).
std::pair<CLI::Option*, CLI::Option*> AddThresholdOptions(CLI::App& app, std::string& mode, double& value);
// --method: fvg/methods/method_flags.h (the registry's names).

}  // namespace fvg
