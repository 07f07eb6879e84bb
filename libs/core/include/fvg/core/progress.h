#pragma once
// Console progress for long work, one facility for every app and library:
//   "[pose refinement: matching] 120/300 pairs, 2.0 s, 60.0 pairs/s, eta 3.0 s"
// on stderr: the count in the step's unit, the elapsed wall time, the rate so far and the time
// left at that rate (items of one step cost about the same). At most a few lines per second
// (the first step and the last one always), silent when disabled (tests) or globally off
// (--quiet). Safe to call from parallel workers. Libraries take a `Progress*` (nullptr = none) or
// a bool in their options; this header stays light (no heavy includes).
#include <chrono>
#include <cstddef>
#include <functional>
#include <mutex>
#include <string>

namespace fvg {

class Progress {
 public:
  // Seconds since any fixed origin (default: std::chrono::steady_clock); tests inject a fake.
  using Clock = std::function<double()>;
  // Receives each finished line (without newline); default: stderr.
  using Sink = std::function<void(const std::string& line)>;

  // `total` 0 = unknown (count and rate, no eta). `unit` names what is counted ("views").
  Progress(std::string task, std::size_t total, bool enabled = true, std::string unit = "");
  Progress(std::string task, std::size_t total, bool enabled, std::string unit, Clock clock, Sink sink);
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void Step(std::size_t done, const std::string& detail = "");  // `done` items so far
  void Add(std::size_t count = 1, const std::string& detail = "");
  // "[task] done: 300 pairs in 5.2 s (57.7 pairs/s)[, detail]".
  void Done(const std::string& detail = "");

  // The total is an upper bound (an iteration limit): the eta reads "eta <= ...".
  void SetTotalIsBound(bool bound) { total_is_bound_ = bound; }
  void SetTotal(std::size_t total);
  // No line (not even Done's) before the task has run this long: work that is usually quick
  // (a small hull) stays silent, long runs of the same code report.
  void SetFirstLineAfter(double seconds) { first_line_after_s_ = seconds; }
  // Wall time so far without the time handed to Exclude (work of another step done in
  // between, e.g. the keypoint re-location between bundle-adjustment rounds).
  double ElapsedSeconds() const;
  double ElapsedMs() const { return 1000.0 * ElapsedSeconds(); }
  void Exclude(double seconds);
  std::size_t Count() const;  // items done so far
  const std::string& task() const { return task_; }
  // Whether lines would be printed now (enabled and not globally off): lets callers skip
  // building details nobody reads.
  bool Active() const;

  static void SetGlobalEnabled(bool enabled);  // e.g. --quiet
  static bool GlobalEnabled();

  // The pieces of a line, exposed for tests and for summaries.
  // "0.4 s", "12.3 s", "2 min 05 s", "1 h 02 min".
  static std::string FormatDuration(double seconds);
  // "57.1", "0.523", "250", "1.2e+04": three significant digits below 100.
  static std::string FormatRate(double per_second);
  // "[task] done/total unit, elapsed, rate unit/s, eta T[: detail]" (see the class comment).
  static std::string FormatLine(const std::string& task, std::size_t done, std::size_t total, bool total_is_bound,
                                const std::string& unit, double elapsed_s, const std::string& detail);

  // Minimum time between two lines of one Progress (the last step always prints).
  static constexpr double kMinIntervalSeconds = 0.25;

 private:
  void Report(std::size_t done, const std::string& detail);  // mutex_ held

  std::string task_;
  std::size_t total_;
  bool enabled_;
  std::string unit_;
  Clock clock_;
  Sink sink_;
  bool total_is_bound_ = false;
  double first_line_after_s_ = 0.0;
  mutable std::mutex mutex_;
  double start_s_ = 0.0;
  double last_line_s_ = 0.0;
  bool printed_ = false;
  double excluded_s_ = 0.0;
  std::size_t done_ = 0;
};

// Wall-clock stopwatch in milliseconds.
class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  double ElapsedMs() const {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count();
  }
  void Restart() { start_ = std::chrono::steady_clock::now(); }

 private:
  std::chrono::steady_clock::time_point start_;
};

}  // namespace fvg
