#include "fvg/app/app.h"

#include <chrono>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <memory>
#include <sstream>

#include "fvg/core/demand.h"
#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/core/limits.h"
#include "fvg/core/memory.h"
#include "fvg/core/output_folder.h"
#include "fvg/core/progress.h"
#include "fvg/core/provenance.h"
#include "fvg/app/version.h"

namespace fvg {
namespace {
std::string g_app_name = "fvg";
std::string g_command_line;
bool g_quiet = false;
const CLI::App* g_app = nullptr;  // the parsed command line, for config.toml

// Thrown by --dump-flags once it has printed the table (exit 0, like --help).
struct FlagsDumped {};

// Every option of `app` (and of its option groups) as JSON: what scripts/cli_table.py turns into
// docs/cli.md and checks for one vocabulary across the apps.
Json DescribeOptions(const CLI::App& app) {
  Json options = Json::array();
  for (const CLI::Option* option : app.get_options({})) {
    if (option->get_group().empty()) continue;  // hidden (--dump-flags itself)
    const bool flag = option->get_expected_min() == 0;
    options.push_back({{"name", option->get_name(false, true)},
                       {"long_names", option->get_lnames()},
                       {"short_names", option->get_snames()},
                       {"description", option->get_description()},
                       {"default", option->get_default_str()},
                       {"type", flag ? std::string("FLAG") : option->get_type_name()},
                       {"required", option->get_required()},
                       {"group", option->get_group()}});
  }
  for (const CLI::App* group : app.get_subcommands({}))
    for (Json& option : DescribeOptions(*group)) options.push_back(std::move(option));
  return options;
}

// POSIX shell quoting: words made only of safe characters stay bare, others are single-quoted
// (a ' inside becomes '\''), so the line can be pasted into a shell to repeat the run.
std::string ShellQuote(const std::string& word) {
  const bool safe = !word.empty() && word.find_first_not_of(
                                         "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
                                         "_-+=.,/:@%") == std::string::npos;
  if (safe) return word;
  std::string quoted = "'";
  for (const char c : word) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

std::unique_ptr<OutputFolder> g_output;

// One line: library messages (OpenCV's) carry newlines.
std::string OneLine(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

int Fail(const std::string& name, const std::string& what, int code) {
  std::cerr << name << ": error: " << OneLine(what) << (code == 2 ? " (see --help)" : "") << "\n";
  return code;
}
}  // namespace

const std::string& CommandLine() { return g_command_line; }

int RunApp(const std::string& name, const std::string& description, int argc, char** argv,
           const std::function<void(CLI::App&)>& configure, const std::function<void()>& run) {
  RetainFreedMemory();  // fvg/core/memory.h: freed buffers reused, not page-faulted in again
  g_app_name = name;
  g_command_line.clear();
  for (int i = 0; i < argc; ++i) g_command_line += (i ? " " : "") + ShellQuote(argv[i]);
  SetProvenance({{"version", VersionNumber()}, {"git_commit", GitCommit()}, {"command_line", g_command_line}});
  CLI::App app{description, name};
  app.set_version_flag("--version", name + " " + VersionString());
  app.add_flag("--quiet,-q", g_quiet, "No progress output on stderr");
  app.set_config("--config", "",
                 "Read options from a TOML (or INI) file, such as the config.toml every run writes into --out; "
                 "options on the command line override it");
  app.add_flag_callback("--dump-flags", [&app] {
       std::cout << Json{{"app", app.get_name()}, {"description", app.get_description()},
                         {"options", DescribeOptions(app)}}.dump(2)
                 << "\n";
       throw FlagsDumped{};
     })
      ->group("")  // hidden: for scripts/cli_table.py
      ->configurable(false);
  try {
    configure(app);
    app.parse(argc, argv);
  } catch (const FlagsDumped&) {
    return 0;
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);  // prints help on stdout, exit 0
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return Fail(name, e.what(), 2);
  } catch (const std::exception& e) {
    return Fail(name, e.what(), 2);
  }
  Progress::SetGlobalEnabled(!g_quiet);
  g_app = &app;
  int code = 0;
  try {
    run();
    if (g_output) g_output->Commit();
  } catch (const UsageError& e) {
    code = Fail(name, e.what(), 2);
  } catch (const Error& e) {
    code = Fail(name, e.what(), 1);
  } catch (const std::bad_alloc&) {
    code = Fail(name, "out of memory (std::bad_alloc); an input or option asks for more than this machine has", 1);
  } catch (const std::exception& e) {
    code = Fail(name, e.what(), 1);
  } catch (...) {
    code = Fail(name, "unknown failure", 1);
  }
  g_app = nullptr;
  g_output.reset();  // uncommitted: its temporary folder goes, --out stays as it was
  return code;
}

std::filesystem::path OpenOutputFolder(const std::filesystem::path& out) {
  FVG_DEMAND(g_output == nullptr, "the output folder was opened twice");
  g_output = std::make_unique<OutputFolder>(out, g_app_name);
  return g_output->path();
}

void WriteSummary(const std::filesystem::path& out_dir, const std::string& app, Json summary) {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  summary["app"] = app;
  for (const auto& [key, value] : Provenance().items()) summary[key] = value;
  summary["finished_at"] = stamp;
  WriteJsonFile(out_dir / "summary.json", summary);
  if (g_app != nullptr) WriteResolvedConfig(out_dir / "config.toml");
}

void WriteResolvedConfig(const std::filesystem::path& file) {
  FVG_DEMAND(g_app != nullptr, "no parsed command line to write as a configuration");
  // The options given (on the command line or by --config) are settings; the others are written
  // as comments with their defaults, so the file shows every value and reads back as the same run
  // (apps tell a given option from a default one, e.g. fvg-silhouettes --dilate). An option with
  // no default that was not given (CLI11 writes name="") is left out.
  std::istringstream lines(g_app->config_to_str(true, false));
  std::string text = "# " + g_app->get_name() + " " + VersionString() +
                     ": the options of this run; defaults as comments.\n"
                     "# Repeat it with: " + g_app->get_name() + " --config config.toml --out DIR (relative paths "
                     "are relative to the folder it ran in)\n";
  for (std::string line; std::getline(lines, line);) {
    const std::size_t eq = line.find('=');
    const CLI::Option* option = eq == std::string::npos ? nullptr : g_app->get_option_no_throw("--" + line.substr(0, eq));
    if (option != nullptr && option->count() == 0) {
      if (line.compare(eq, std::string::npos, "=\"\"") == 0) continue;
      text += "# ";
    }
    text += line + "\n";
  }
  WriteFileAtomic(file, text);
}

bool Quiet() { return g_quiet; }

void LogInfo(const std::string& message) {
  if (!g_quiet) std::fprintf(stderr, "[%s] %s\n", g_app_name.c_str(), message.c_str());
}

CLI::Validator WithinLimit(double low, const Limit& limit) {
  return CLI::Validator(
      [low, &limit](std::string& text) -> std::string {
        double value = 0;
        if (!CLI::detail::lexical_cast(text, value)) return "'" + text + "' is not a number";
        if (!(value >= low)) return "value " + text + " is below " + CLI::detail::to_string(low);
        if (!limit.Allows(value)) return limit.Message(value);
        return {};
      },
      "[" + CLI::detail::to_string(low) + ".." + limit.env + "]");
}

CLI::Option* AddOutsideImageOption(CLI::App& app, std::string& policy) {
  return app
      .add_option("--outside-image", policy,
                  "What a projection outside an image means: ignore (that view does not veto; a point no view "
                  "sees is outside), inside (that view does not veto) or outside (that view carves it)")
      ->check(CLI::IsMember({"ignore", "inside", "outside"}))
      ->capture_default_str();
}

CLI::Option* AddThreadsOption(CLI::App& app, int& threads, const std::string& what) {
  return app.add_option("--threads", threads, "Worker threads (0 = all cores): " + what)
      ->check(WithinLimit(0, limits::kThreads))
      ->capture_default_str();
}

CLI::Option* AddNormalMarginOption(CLI::App& app, double& margin_deg) {
  return app
      .add_option("--normal-margin", margin_deg,
                  "A grasp holds when it is force closure with every friction cone narrowed by this angle "
                  "(deg; the reconstruction's normal error it tolerates)")
      ->check(CLI::Range(0.0, 89.0))
      ->capture_default_str();
}

void AddGraspThresholdOptions(CLI::App& app, double& max_cei_deg, double& max_eegi_deg) {
  app.add_option("--max-cei", max_cei_deg,
                 "Phi_CEI: the largest mean tilt of the contact normals out of the grip plane (deg)")
      ->check(CLI::Range(0.0, 90.0))
      ->capture_default_str();
  app.add_option("--max-eegi", max_eegi_deg,
                 "Phi_EEGI: the largest mean deviation of the projected normals' pairwise angles from 120 deg (deg)")
      ->check(CLI::Range(0.0, 180.0))
      ->capture_default_str();
}

CLI::Option* AddObjectiveOption(CLI::App& app, std::string& objective, const std::vector<std::string>& names) {
  return app
      .add_option("--objective", objective,
                  "How the planner ranks grasps: lexicographic (forces first: the smallest CEI/EEGI deviation, then "
                  "the largest prism), paper-area (the paper's rule: the largest outer triangle under the "
                  "thresholds) or penalized (area x (1 - w (CEI/Phi + EEGI/Phi)/2))")
      ->check(CLI::IsMember(names))
      ->capture_default_str();
}

CLI::Option* AddFrictionOption(CLI::App& app, double& friction) {
  return app.add_option("--friction", friction, "Friction coefficient mu of epsilon and force closure")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
}

CLI::Option* AddCenterMethodOption(CLI::App& app, std::string& method) {
  return app
      .add_option("--center-method", method,
                  "How the compression centre is found: deepest (the deepest point of the visual hull) or "
                  "centroid-rays (the paper's least-squares point of the silhouette centroids' rays)")
      ->check(CLI::IsMember({"deepest", "centroid-rays"}))
      ->capture_default_str();
}

CLI::Option* AddTablePlaneOption(CLI::App& app, std::string& choice) {
  return app
      .add_option("--table-plane", choice,
                  "Bound the visual hull by the table the object rests on (nothing below it is object): auto (the "
                  "table the dataset states, e.g. fvg-render's scene.table; fvg-run --object: z = 0), on (that, "
                  "else z = 0), off")
      ->check(CLI::IsMember({"auto", "on", "off"}))
      ->capture_default_str();
}

CLI::Option* AddSuspectViewsOption(CLI::App& app, std::string& action) {
  return app
      .add_option("--suspect-views", action,
                  "Views whose mask carves away what every other view keeps: keep (report only), drop or repair")
      ->check(CLI::IsMember({"keep", "drop", "repair"}))
      ->capture_default_str();
}

std::pair<CLI::Option*, CLI::Option*> AddThresholdOptions(CLI::App& app, std::string& mode, double& value) {
  CLI::Option* mode_option =
      app.add_option("--threshold", mode,
                     "Silhouette threshold: auto (difference to the border's background colour, Otsu + "
                     "hysteresis), fixed (--threshold-value), otsu or colour-key")
          ->check(CLI::IsMember({"auto", "fixed", "otsu", "colour-key"}))
          ->capture_default_str();
  CLI::Option* value_option =
      app.add_option("--threshold-value", value, "Grey level of --threshold fixed (0..255)")->capture_default_str();
  return {mode_option, value_option};
}

}  // namespace fvg
