#include "fvg/calib/stage_progress.h"

#include <cstdio>

namespace fvg {
namespace {

std::string Seconds(double ms) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.1f s", ms / 1000.0);
  return text;
}

}  // namespace

StageProgress::StageProgress(const std::string& stage, std::size_t total, std::string unit, bool enabled)
    : progress_("pose refinement: " + stage, total, enabled), total_(total), unit_(std::move(unit)) {}

void StageProgress::Add(std::size_t count) {
  const std::lock_guard<std::mutex> lock(mutex_);
  done_ += count;
  const double elapsed = ElapsedMs();
  std::string detail = unit_ + ", " + Seconds(elapsed);
  // The rate so far predicts the rest (items of one stage cost about the same).
  if (done_ > 0 && done_ < total_) detail += ", eta " + Seconds(elapsed * static_cast<double>(total_ - done_) / done_);
  progress_.Step(done_, detail);
}

void StageProgress::Done(const std::string& detail) {
  const std::lock_guard<std::mutex> lock(mutex_);
  progress_.Done(Seconds(ElapsedMs()) + (detail.empty() ? "" : ", " + detail));
}

}  // namespace fvg
