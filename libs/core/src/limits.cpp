#include "fvg/core/limits.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "fvg/core/error.h"

namespace fvg {

namespace {
std::string Number(double v) {
  char buffer[64];
  if (v == std::floor(v) && std::abs(v) < 1e15) std::snprintf(buffer, sizeof buffer, "%.0f", v);
  else std::snprintf(buffer, sizeof buffer, "%.6g", v);
  return buffer;
}
}  // namespace

double Limit::Value() const {
  const char* text = std::getenv(env);
  if (text == nullptr || *text == '\0') return default_value;
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(v) || !(v > 0))
    throw UsageError(std::string(env) + ": '" + text + "' is not a positive number (it sets the limit on " + what + ")");
  return v;
}

std::string Limit::Message(double value) const {
  return Number(value) + " " + what + " is above the limit of " + Number(Value()) + " (set " + env +
         " to raise it)";
}

}  // namespace fvg
