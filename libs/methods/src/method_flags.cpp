#include "fvg/methods/method_flags.h"

#include <algorithm>

#include "fvg/app/app.h"

namespace fvg {

CLI::Option* AddMethodOption(CLI::App& app, std::string& method, const std::function<bool(const Reconstructor&)>& keep) {
  std::vector<std::string> names;
  std::string help = "Reconstruction method: ";
  for (const std::string& name : ReconstructorNames()) {
    const std::unique_ptr<Reconstructor> m = MakeReconstructor(name);
    if (keep && !keep(*m)) continue;
    help += (names.empty() ? "" : ", ") + name + " (" + m->Description() + ")";
    names.push_back(name);
  }
  return app.add_option("--method", method, help)->check(CLI::IsMember(names))->capture_default_str();
}

void MethodFlags::Add(CLI::App& app, const std::function<bool(const Reconstructor&)>& keep) {
  for (const SharedMethodOption& shared : RegisteredMethodOptions()) {
    if (keep && std::none_of(shared.methods.begin(), shared.methods.end(),
                             [&](const std::string& name) { return keep(*MakeReconstructor(name)); }))
      continue;
    const MethodOption& o = shared.option;
    Bound& b = bound_.emplace_back();
    b.name = o.name;
    b.type = o.value.type();
    const std::string flag = "--" + o.name;
    if (o.value.is_boolean()) {
      b.flag = o.value.get<bool>();
      app.add_flag(flag, b.flag, o.help);
      continue;
    }
    CLI::Option* option = nullptr;
    if (o.value.is_number_integer()) {
      b.integer = o.value.get<long long>();
      option = app.add_option(flag, b.integer, o.help);
    } else if (o.value.is_number()) {
      b.number = o.value.get<double>();
      option = app.add_option(flag, b.number, o.help);
    } else {
      b.text = o.value.get<std::string>();
      option = app.add_option(flag, b.text, o.help);
    }
    if (!o.choices.empty()) option->check(CLI::IsMember(o.choices));
    if (o.limit) {
      option->check(WithinLimit(o.min.value_or(0.0), *o.limit));
    } else if (o.min && o.max) {
      if (o.value.is_number_integer())
        option->check(CLI::Range(static_cast<long long>(*o.min), static_cast<long long>(*o.max)));
      else
        option->check(CLI::Range(*o.min, *o.max));
    } else if (o.min && *o.min == 0.0) {
      option->check(CLI::NonNegativeNumber);
    } else if (o.min) {
      option->check(CLI::Range(*o.min, std::numeric_limits<double>::max()));
    }
    option->capture_default_str();
  }
}

Json MethodFlags::Values() const {
  Json values = Json::object();
  for (const Bound& b : bound_) {
    if (b.type == Json::value_t::boolean) values[b.name] = b.flag;
    else if (b.type == Json::value_t::number_integer || b.type == Json::value_t::number_unsigned) values[b.name] = b.integer;
    else if (b.type == Json::value_t::number_float) values[b.name] = b.number;
    else values[b.name] = b.text;
  }
  return values;
}

}  // namespace fvg
