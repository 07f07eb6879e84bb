#pragma once
// Console progress for long work: "[fvg-render] rendering 3/13 ..." on stderr, at most a few
// lines per second, silent when disabled (tests, --quiet).
#include <chrono>
#include <cstddef>
#include <string>

namespace fvg {

class Progress {
 public:
  Progress(std::string task, std::size_t total, bool enabled = true);
  void Step(std::size_t done, const std::string& detail = "");
  void Done(const std::string& detail = "");
  static void SetGlobalEnabled(bool enabled);  // e.g. --quiet

 private:
  std::string task_;
  std::size_t total_;
  bool enabled_;
  std::chrono::steady_clock::time_point last_;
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
