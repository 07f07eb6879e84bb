#pragma once
// Progress of one stage of pose refinement with an estimated time to completion, safe to call
// from parallel workers: "[pose refinement: matching] 120/300 pairs, 2.1 s, eta 3.1 s" on stderr
// (through fvg::Progress: rate-limited, silent with --quiet).
#include <cstddef>
#include <mutex>
#include <string>

#include "fvg/core/progress.h"

namespace fvg {

class StageProgress {
 public:
  StageProgress(const std::string& stage, std::size_t total, std::string unit, bool enabled = true);
  void Add(std::size_t count = 1);         // thread-safe
  void Done(const std::string& detail = "");
  // Wall time of the stage so far, without the time handed to Exclude (work of another stage
  // done in between, e.g. the keypoint re-location between bundle-adjustment rounds).
  double ElapsedMs() const { return watch_.ElapsedMs() - excluded_ms_; }
  void Exclude(double ms) { excluded_ms_ += ms; }

 private:
  std::mutex mutex_;
  Progress progress_;
  std::size_t total_;
  std::size_t done_ = 0;
  std::string unit_;
  Stopwatch watch_;
  double excluded_ms_ = 0.0;
};

}  // namespace fvg
