#pragma once
// FVG_DEMAND(condition, message): a bug check, beside fvg::Require (fvg/core/error.h, a user
// error). When `condition` is false the program has a bug, not bad input, so it prints
// "fvg: internal error at FILE:LINE: MESSAGE (failed: CONDITION)" on stderr and aborts: no
// exception that a caller could report as the user's fault (Drake's DRAKE_DEMAND beside
// DRAKE_THROW_UNLESS). Checked in every build type; `message` is evaluated only on failure.
#include <cstdio>
#include <cstdlib>
#include <string>

namespace fvg::internal {
[[noreturn]] inline void DemandFailed(const char* condition, const std::string& message, const char* file, int line) {
  std::fprintf(stderr, "fvg: internal error at %s:%d: %s (failed: %s)\n", file, line, message.c_str(), condition);
  std::fflush(stderr);
  std::abort();
}
}  // namespace fvg::internal

#define FVG_DEMAND(condition, message)                                                          \
  do {                                                                                          \
    if (!(condition)) ::fvg::internal::DemandFailed(#condition, (message), __FILE__, __LINE__); \
  } while (false)
