#include <algorithm>
#include <cmath>
#include <mutex>
#include <sstream>

#include "built_in.h"
#include "fvg/core/demand.h"
#include "fvg/core/error.h"
#include "fvg/methods/reconstructor.h"

namespace fvg {

namespace {

struct Entry {
  std::string name;
  ReconstructorFactory factory;
};

// The built-in methods: one line each (their factories are defined in src/<method>.cpp).
std::vector<Entry> BuiltInMethods() {
  return {{"sphere", [] { return methods::MakeSphereCompression(CompressionMode::kFast); }},
          {"sphere-paper", [] { return methods::MakeSphereCompression(CompressionMode::kPaper); }},
          {"exact-hull", methods::MakeExactHull},
          {"voxel", methods::MakeVoxelCarving}};
}

std::string TypeName(const Json& value) {
  if (value.is_boolean()) return "a flag";
  if (value.is_number_integer()) return "an integer";
  if (value.is_number()) return "a number";
  return "text";
}

// Same type for a command line: integers and numbers differ, everything else by JSON type.
bool SameType(const Json& a, const Json& b) {
  if (a.is_number() && b.is_number()) return a.is_number_integer() == b.is_number_integer();
  return a.type() == b.type();
}

class Registry {
 public:
  Registry() {
    for (Entry& e : BuiltInMethods()) Add(std::move(e));
  }
  void Add(Entry entry) {
    std::lock_guard<std::mutex> lock(mutex_);
    Require(!entry.name.empty(), "reconstruction method: empty name");
    for (const Entry& e : entries_) Require(e.name != entry.name, "reconstruction method '" + entry.name + "' is registered twice");
    const std::unique_ptr<Reconstructor> made = entry.factory();
    FVG_DEMAND(made && made->Name() == entry.name, "the factory of method '" + entry.name + "' makes another method");
    // One flag per option name across the methods: a shared name must mean one type and default.
    for (const MethodOption& o : made->Options()) {
      for (SharedMethodOption& shared : options_) {
        if (shared.option.name != o.name) continue;
        Require(SameType(shared.option.value, o.value) && shared.option.value == o.value,
                "method '" + entry.name + "': option '" + o.name + "' (" + o.value.dump() + ") differs from method '" +
                    shared.methods.front() + "''s (" + shared.option.value.dump() + ")");
      }
    }
    for (const MethodOption& o : made->Options()) {
      auto it = std::find_if(options_.begin(), options_.end(), [&](const auto& s) { return s.option.name == o.name; });
      if (it == options_.end()) options_.push_back({o, {entry.name}});
      else it->methods.push_back(entry.name);
    }
    entries_.push_back(std::move(entry));
  }
  std::vector<std::string> Names() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<std::string> names;
    for (const Entry& e : entries_) names.push_back(e.name);
    return names;
  }
  ReconstructorFactory Find(const std::string& name) const {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const Entry& e : entries_)
      if (e.name == name) return e.factory;
    return {};
  }
  std::vector<SharedMethodOption> Options() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return options_;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<Entry> entries_;
  std::vector<SharedMethodOption> options_;
};

Registry& TheRegistry() {
  static Registry registry;
  return registry;
}

std::string Known() {
  std::string text;
  for (const std::string& name : ReconstructorNames()) text += (text.empty() ? "" : ", ") + name;
  return text;
}

}  // namespace

std::string ToString(ReconstructionStatus status) {
  switch (status) {
    case ReconstructionStatus::kOk: return "ok";
    case ReconstructionStatus::kOkFallback: return "ok-fallback";
    case ReconstructionStatus::kNotClosed: return "not-closed";
    case ReconstructionStatus::kEmpty: return "empty";
    case ReconstructionStatus::kSkipped: return "skipped";
    case ReconstructionStatus::kFailed: return "failed";
    case ReconstructionStatus::kError: return "error";
  }
  return "unknown";
}

bool HasSurface(ReconstructionStatus status) {
  return status == ReconstructionStatus::kOk || status == ReconstructionStatus::kOkFallback ||
         status == ReconstructionStatus::kNotClosed;
}

std::shared_ptr<const VisualHullTest> ReconstructionInput::Hull() const {
  if (hull) return hull;
  return std::make_shared<const VisualHullTest>(cameras, masks, hull_options);
}

std::unique_ptr<ProgressiveReconstruction> Reconstructor::Start(const ReconstructionInput&) const { return nullptr; }

void Reconstructor::Configure(const Json& values) {
  Require(values.is_object(), Name() + " options: expected a JSON object, got " + values.dump());
  for (const MethodOption& o : Options()) {
    if (!values.contains(o.name)) continue;
    Json value = values.at(o.name);
    const std::string what = "--" + o.name + " " + (value.is_string() ? value.get<std::string>() : value.dump());
    // A whole number given for a real option is that number.
    if (o.value.is_number_float() && value.is_number()) value = value.get<double>();
    Require(SameType(value, o.value), what + ": expected " + TypeName(o.value));
    if (value.is_string() && !o.choices.empty()) {
      const std::string text = value.get<std::string>();
      if (std::find(o.choices.begin(), o.choices.end(), text) == o.choices.end()) {
        std::string list;
        for (const std::string& c : o.choices) list += (list.empty() ? "" : ", ") + c;
        throw Error(what + ": expected one of " + list);
      }
    }
    if (value.is_number()) {
      const double x = value.get<double>();
      Require(std::isfinite(x), what + ": not a finite number");
      if (o.min) Require(x >= *o.min, what + ": below " + Json(*o.min).dump());
      if (o.max) Require(x <= *o.max, what + ": above " + Json(*o.max).dump());
      if (o.limit) Require(o.limit->Allows(x), "--" + o.name + ": " + o.limit->Message(x));
    }
    Set(o.name, value);
  }
  std::string why;  // Check() names the options struct: "sphere compression options: ..."
  if (!Check(&why)) throw Error(why);
}

void RegisterReconstructor(const std::string& name, ReconstructorFactory factory) {
  TheRegistry().Add({name, std::move(factory)});
}

std::vector<std::string> ReconstructorNames() { return TheRegistry().Names(); }

bool HasReconstructor(const std::string& name) { return static_cast<bool>(TheRegistry().Find(name)); }

std::unique_ptr<Reconstructor> MakeReconstructor(const std::string& name) {
  const ReconstructorFactory factory = TheRegistry().Find(name);
  if (!factory) throw UsageError("unknown method '" + name + "' (expected " + Known() + ")");
  return factory();
}

std::unique_ptr<Reconstructor> MakeReconstructor(const std::string& name, const Json& options) {
  std::unique_ptr<Reconstructor> method = MakeReconstructor(name);
  method->Configure(options);
  return method;
}

std::vector<std::string> ParseMethodList(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    if (!HasReconstructor(item)) throw UsageError("unknown method '" + item + "' (expected " + Known() + ")");
    out.push_back(item);
  }
  if (out.empty()) throw UsageError("no method given (expected a comma-separated list of " + Known() + ")");
  return out;
}

std::vector<SharedMethodOption> RegisteredMethodOptions() { return TheRegistry().Options(); }

void CheckMethodOptionNames(const Json& values) {
  if (!values.is_object()) throw UsageError("method options: expected a JSON object, got " + values.dump());
  const std::vector<SharedMethodOption> options = RegisteredMethodOptions();
  for (const auto& [key, value] : values.items()) {
    const bool known = std::any_of(options.begin(), options.end(), [&](const auto& o) { return o.option.name == key; });
    if (!known) throw UsageError("method options: no method has an option '" + key + "'");
  }
}

}  // namespace fvg
