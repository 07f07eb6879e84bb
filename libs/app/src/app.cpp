#include "fvg/app/app.h"

#include <chrono>
#include <cstdio>
#include <ctime>
#include <iostream>

#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/core/progress.h"

#ifndef FVG_VERSION
#define FVG_VERSION "0.1.0"
#endif

namespace fvg {
namespace {
std::string g_app_name = "fvg";
bool g_quiet = false;
}  // namespace

int RunApp(const std::string& name, const std::string& description, int argc, char** argv,
           const std::function<void(CLI::App&)>& configure, const std::function<void()>& run) {
  g_app_name = name;
  CLI::App app{description, name};
  app.set_version_flag("--version", std::string(FVG_VERSION));
  app.add_flag("--quiet,-q", g_quiet, "No progress output on stderr");
  try {
    configure(app);
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);  // prints help on stdout, exit 0
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << name << ": error: " << e.what() << " (see --help)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << name << ": error: " << e.what() << "\n";
    return 2;
  }
  Progress::SetGlobalEnabled(!g_quiet);
  try {
    run();
  } catch (const Error& e) {
    std::cerr << name << ": error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << name << ": error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

void PrepareOutputDir(const std::filesystem::path& dir) {
  Require(!dir.empty(), "no output folder given (--out)");
  std::error_code ec;
  if (std::filesystem::exists(dir, ec) && !std::filesystem::is_directory(dir, ec))
    throw Error(dir.string() + ": exists and is not a folder");
  EnsureDirectory(dir);
}

void WriteSummary(const std::filesystem::path& out_dir, const std::string& app, Json summary) {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  summary["app"] = app;
  summary["version"] = FVG_VERSION;
  summary["finished_at"] = stamp;
  WriteJsonFile(out_dir / "summary.json", summary);
}

void LogInfo(const std::string& message) {
  if (!g_quiet) std::fprintf(stderr, "[%s] %s\n", g_app_name.c_str(), message.c_str());
}

}  // namespace fvg
