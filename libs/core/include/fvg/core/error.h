#pragma once
// One exception type for every user-facing failure: the message names the file (and line)
// and what is wrong, so an app can print it as its one-line reason and exit non-zero.
#include <stdexcept>
#include <string>

namespace fvg {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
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

}  // namespace fvg
