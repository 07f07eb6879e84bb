#pragma once
// Private to fvg_calib: a parallel loop over independent items (views, pairs, tracks) on TBB.
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <cstddef>

namespace fvg::calib_internal {

inline int ThreadCount(int num_threads) {
  return num_threads > 0 ? num_threads : tbb::this_task_arena::max_concurrency();
}

// Runs body(i) for i in [0, n) on up to num_threads threads (0: all cores).
template <typename Body>
void ParallelFor(std::size_t n, int num_threads, const Body& body) {
  if (n == 0) return;
  const int threads = ThreadCount(num_threads);
  if (threads == 1 || n == 1) {
    for (std::size_t i = 0; i < n; ++i) body(i);
    return;
  }
  tbb::task_arena arena(threads);
  arena.execute([&] { tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) { body(i); }); });
}

}  // namespace fvg::calib_internal
