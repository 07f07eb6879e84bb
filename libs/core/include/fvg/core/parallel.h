#pragma once
// Independent work items on TBB, with the error of the first failing one (by index) rethrown.
#include <tbb/parallel_for.h>

#include <cstddef>
#include <exception>
#include <vector>

namespace fvg {

// f(i) for every i < n in parallel. Every item runs even when another throws; then the
// exception of the lowest failing index is rethrown, so the error does not depend on timing.
template <typename F>
void ForEachInParallel(std::size_t n, F&& f) {
  std::vector<std::exception_ptr> errors(n);
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
    try {
      f(i);
    } catch (...) {
      errors[i] = std::current_exception();
    }
  });
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace fvg
