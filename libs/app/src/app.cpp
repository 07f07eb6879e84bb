#include "fvg/app/app.h"

#include <chrono>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <memory>

#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/core/limits.h"
#include "fvg/core/output_folder.h"
#include "fvg/core/progress.h"
#include "fvg/core/provenance.h"
#include "fvg/app/version.h"

namespace fvg {
namespace {
std::string g_app_name = "fvg";
std::string g_command_line;
bool g_quiet = false;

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
  g_app_name = name;
  g_command_line.clear();
  for (int i = 0; i < argc; ++i) g_command_line += (i ? " " : "") + ShellQuote(argv[i]);
  SetProvenance({{"version", VersionNumber()}, {"git_commit", GitCommit()}, {"command_line", g_command_line}});
  CLI::App app{description, name};
  app.set_version_flag("--version", name + " " + VersionString());
  app.add_flag("--quiet,-q", g_quiet, "No progress output on stderr");
  try {
    configure(app);
    app.parse(argc, argv);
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
  g_output.reset();  // uncommitted: its temporary folder goes, --out stays as it was
  return code;
}

std::filesystem::path OpenOutputFolder(const std::filesystem::path& out) {
  Require(g_output == nullptr, "internal: the output folder was opened twice");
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
}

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

}  // namespace fvg
