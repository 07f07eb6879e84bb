#pragma once
// The registry's methods on a CLI11 command line (apps only: this header includes CLI11).
#include <CLI/CLI.hpp>
#include <deque>
#include <functional>
#include <string>
#include <vector>

#include "fvg/core/json.h"
#include "fvg/methods/reconstructor.h"

namespace fvg {

// --method NAME, one of the registered methods that `keep` accepts (all when empty); the help
// lists each with its description.
CLI::Option* AddMethodOption(CLI::App& app, std::string& method,
                             const std::function<bool(const Reconstructor&)>& keep = {});

// One flag per option of the registered methods (RegisteredMethodOptions(): its name, help,
// type, range or choices, and the method's default), bound to values kept here; Values() gives
// them as the JSON object Reconstructor::Configure takes. With `keep`, only the options of the
// methods it accepts.
class MethodFlags {
 public:
  void Add(CLI::App& app, const std::function<bool(const Reconstructor&)>& keep = {});
  Json Values() const;

 private:
  struct Bound {
    std::string name;
    Json::value_t type = Json::value_t::null;
    bool flag = false;
    long long integer = 0;
    double number = 0.0;
    std::string text;
  };
  std::deque<Bound> bound_;  // stable addresses: CLI11 keeps pointers
};

}  // namespace fvg
