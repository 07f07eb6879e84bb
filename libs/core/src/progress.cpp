#include "fvg/core/progress.h"

#include <atomic>
#include <cstdio>

namespace fvg {
namespace {
std::atomic<bool> g_progress_enabled{true};
}

void Progress::SetGlobalEnabled(bool enabled) { g_progress_enabled = enabled; }

Progress::Progress(std::string task, std::size_t total, bool enabled)
    : task_(std::move(task)), total_(total), enabled_(enabled), last_() {}

void Progress::Step(std::size_t done, const std::string& detail) {
  if (!enabled_ || !g_progress_enabled) return;
  const auto now = std::chrono::steady_clock::now();
  // At most ~4 lines a second, but always the last step.
  if (done < total_ && now - last_ < std::chrono::milliseconds(250)) return;
  last_ = now;
  std::fprintf(stderr, "[%s] %zu/%zu%s%s\n", task_.c_str(), done, total_, detail.empty() ? "" : " ",
               detail.c_str());
}

void Progress::Done(const std::string& detail) {
  if (!enabled_ || !g_progress_enabled) return;
  std::fprintf(stderr, "[%s] done%s%s\n", task_.c_str(), detail.empty() ? "" : ": ", detail.c_str());
}

}  // namespace fvg
