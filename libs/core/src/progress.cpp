#include "fvg/core/progress.h"

#include <atomic>
#include <cmath>
#include <cstdio>

namespace fvg {
namespace {

std::atomic<bool> g_progress_enabled{true};

double SteadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void PrintToStderr(const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); }

std::string WithUnit(const std::string& unit) { return unit.empty() ? std::string() : " " + unit; }

std::string RateText(double per_second, const std::string& unit) {
  return Progress::FormatRate(per_second) + (unit.empty() ? " /s" : " " + unit + "/s");
}

}  // namespace

void Progress::SetGlobalEnabled(bool enabled) { g_progress_enabled = enabled; }
bool Progress::GlobalEnabled() { return g_progress_enabled; }

Progress::Progress(std::string task, std::size_t total, bool enabled, std::string unit)
    : Progress(std::move(task), total, enabled, std::move(unit), SteadySeconds, PrintToStderr) {}

Progress::Progress(std::string task, std::size_t total, bool enabled, std::string unit, Clock clock, Sink sink)
    : task_(std::move(task)),
      total_(total),
      enabled_(enabled),
      unit_(std::move(unit)),
      clock_(clock ? std::move(clock) : Clock(SteadySeconds)),
      sink_(sink ? std::move(sink) : Sink(PrintToStderr)) {
  start_s_ = clock_();
}

bool Progress::Active() const { return enabled_ && g_progress_enabled; }

void Progress::SetTotal(std::size_t total) {
  const std::lock_guard<std::mutex> lock(mutex_);
  total_ = total;
}

double Progress::ElapsedSeconds() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return clock_() - start_s_ - excluded_s_;
}

void Progress::Exclude(double seconds) {
  const std::lock_guard<std::mutex> lock(mutex_);
  excluded_s_ += seconds;
}

std::size_t Progress::Count() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return done_;
}

void Progress::Step(std::size_t done, const std::string& detail) {
  const std::lock_guard<std::mutex> lock(mutex_);
  done_ = done;
  Report(done, detail);
}

void Progress::Add(std::size_t count, const std::string& detail) {
  const std::lock_guard<std::mutex> lock(mutex_);
  done_ += count;
  Report(done_, detail);
}

void Progress::Report(std::size_t done, const std::string& detail) {
  if (!Active()) return;
  const double now = clock_();
  const bool last = total_ > 0 && done >= total_;
  if (now - start_s_ < first_line_after_s_) return;
  if (printed_ && !last && now - last_line_s_ < kMinIntervalSeconds) return;
  printed_ = true;
  last_line_s_ = now;
  sink_(FormatLine(task_, done, total_, total_is_bound_, unit_, now - start_s_ - excluded_s_, detail));
}

void Progress::Done(const std::string& detail) {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (!Active()) return;
  const double elapsed = clock_() - start_s_ - excluded_s_;
  if (!printed_ && elapsed < first_line_after_s_) return;
  std::string line = "[" + task_ + "] done: ";
  if (done_ > 0) {
    line += std::to_string(done_) + WithUnit(unit_) + " in " + FormatDuration(elapsed);
    if (elapsed > 0) line += " (" + RateText(done_ / elapsed, unit_) + ")";
  } else {
    line += FormatDuration(elapsed);
  }
  if (!detail.empty()) line += ", " + detail;
  sink_(line);
}

std::string Progress::FormatDuration(double seconds) {
  char text[48];
  if (!(seconds >= 0)) seconds = 0;
  if (seconds < 99.95) {
    std::snprintf(text, sizeof(text), "%.1f s", seconds);
  } else if (seconds < 3600) {
    const long whole = std::lround(seconds);
    std::snprintf(text, sizeof(text), "%ld min %02ld s", whole / 60, whole % 60);
  } else {
    const long minutes = std::lround(seconds / 60);
    std::snprintf(text, sizeof(text), "%ld h %02ld min", minutes / 60, minutes % 60);
  }
  return text;
}

std::string Progress::FormatRate(double per_second) {
  char text[32];
  if (!(per_second >= 0)) per_second = 0;
  if (per_second >= 1e4)
    std::snprintf(text, sizeof(text), "%.1e", per_second);
  else if (per_second >= 100)
    std::snprintf(text, sizeof(text), "%.0f", per_second);
  else if (per_second >= 10)
    std::snprintf(text, sizeof(text), "%.1f", per_second);
  else
    std::snprintf(text, sizeof(text), "%#.3g", per_second);
  return text;
}

std::string Progress::FormatLine(const std::string& task, std::size_t done, std::size_t total, bool total_is_bound,
                                 const std::string& unit, double elapsed_s, const std::string& detail) {
  std::string line = "[" + task + "] " + std::to_string(done);
  if (total > 0) line += "/" + std::to_string(total);
  line += WithUnit(unit) + ", " + FormatDuration(elapsed_s);
  // The rate needs some work and some time behind it to mean anything.
  if (done > 0 && elapsed_s > 0) {
    const double rate = done / elapsed_s;
    line += ", " + RateText(rate, unit);
    if (total > done) line += std::string(total_is_bound ? ", eta <= " : ", eta ") + FormatDuration((total - done) / rate);
  }
  if (!detail.empty()) line += ": " + detail;
  return line;
}

}  // namespace fvg
