#pragma once
// One exception type for every user-facing failure: the message names the file (and line)
// and what is wrong, so an app can print it as its one-line reason and exit non-zero.
#include <new>
#include <stdexcept>
#include <string>
#include <utility>

namespace fvg {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// A bad command-line value (out of range, unknown name): apps exit 2 for it, as for a parse error.
class UsageError : public Error {
 public:
  explicit UsageError(const std::string& message) : Error(message) {}
};

// Throws fvg::Error(message) when `condition` is false.
inline void Require(bool condition, const std::string& message) {
  if (!condition) throw Error(message);
}

// For checks that explain themselves through a `why` out-parameter:
//   Require(options.Check(&why), "centring: ", why);
// The message is built here, after the check ran. (Writing `"centring: " + why` at the call site
// may concatenate before Check() fills `why`: argument evaluation order is unspecified.)
inline void Require(bool condition, const std::string& context, const std::string& why) {
  if (!condition) throw Error(context + why);
}

// The same for command-line values: throws fvg::UsageError (exit 2).
inline void RequireOption(bool condition, const std::string& message) {
  if (!condition) throw UsageError(message);
}
inline void RequireOption(bool condition, const std::string& context, const std::string& why) {
  if (!condition) throw UsageError(context + why);
}

// Runs `work()`; an exception from it that is not an fvg::Error (std::bad_alloc, a library's
// own exception such as cv::Exception or std::out_of_range) becomes an fvg::Error prefixed by
// `where` (the file being read), so every error names its file.
template <typename Work>
decltype(auto) NameFailures(const std::string& where, Work&& work) {
  try {
    return std::forward<Work>(work)();
  } catch (const Error&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw Error(where + ": out of memory while reading it");
  } catch (const std::exception& e) {
#ifdef FVG_FUZZING
    throw;  // a library exception on fuzzed input is a finding, not a message
#endif
    std::string what = e.what();
    for (char& c : what)
      if (c == '\n' || c == '\r') c = ' ';
    while (!what.empty() && what.back() == ' ') what.pop_back();
    throw Error(where + ": " + what);
  }
}

}  // namespace fvg
