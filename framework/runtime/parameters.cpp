#include "selfmotion/runtime/parameters.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace selfmotion {

const char* to_string(ParamType type) {
  switch (type) {
    case ParamType::kBool: return "bool";
    case ParamType::kInt: return "int";
    case ParamType::kDouble: return "double";
    case ParamType::kString: return "string";
    case ParamType::kDoubleList: return "list of double";
    case ParamType::kStringList: return "list of string";
  }
  return "?";
}

const std::vector<SectionEntry>& section_entries() {
  static const std::vector<SectionEntry> kEntries = {
      {"robot.urdf", ParamType::kString, true, false, "the robot description (URDF)"},
      {"robot.tip", ParamType::kString, false, false, "the tool's frame in the URDF (empty: the end of the chain)"},
      {"robot.geometry", ParamType::kString, true, false, "the arm's collision capsules (configs/robots/NAME.geometry.yaml)"},
      {"robot.q0_deg", ParamType::kDoubleList, false, false, "the arm's start configuration, degrees"},
      {"world.scene", ParamType::kString, true, true,
       "the simulated world (a scene file): read by the simulator and simulated sensors only"},
      {"known.fixtures", ParamType::kString, true, false,
       "fixtures the deployment declares in advance (a scene file of its own, e.g. from CAD); empty: none"},
  };
  return kEntries;
}

const SectionEntry* find_section_entry(const std::string& name) {
  for (const auto& e : section_entries()) {
    if (name == e.name) return &e;
  }
  return nullptr;
}

namespace {

std::string number_text(double v) {
  std::ostringstream s;
  s.precision(15);
  s << v;
  return s.str();
}

template <class T, class F>
std::string join(const std::vector<T>& items, F&& item_text) {
  std::string out = "[";
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? ", " : "") + item_text(items[i]);
  return out + "]";
}

std::string range_error(double v, const ParamSpec& spec) {
  if (std::isnan(v)) return "expected a number, got NaN";
  if (v < spec.min || v > spec.max) {
    return "value " + number_text(v) + " out of range [" + number_text(spec.min) + ", " +
           number_text(spec.max) + "]";
  }
  return {};
}

}  // namespace

std::string to_string(const ParamValue& value) {
  struct Visitor {
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(std::int64_t i) const { return std::to_string(i); }
    std::string operator()(double d) const { return number_text(d); }
    std::string operator()(const std::string& s) const { return s; }
    std::string operator()(const std::vector<double>& v) const { return join(v, number_text); }
    std::string operator()(const std::vector<std::string>& v) const {
      return join(v, [](const std::string& s) { return s; });
    }
  };
  return std::visit(Visitor{}, value);
}

std::string check_param(const ParamSpec& spec, const ParamValue& value) {
  switch (spec.type) {
    case ParamType::kBool:
      return std::holds_alternative<bool>(value) ? "" : "expected bool";
    case ParamType::kInt:
      if (!std::holds_alternative<std::int64_t>(value)) return "expected int";
      return range_error(static_cast<double>(std::get<std::int64_t>(value)), spec);
    case ParamType::kDouble:
      if (!std::holds_alternative<double>(value)) return "expected double";
      return range_error(std::get<double>(value), spec);
    case ParamType::kString: {
      if (!std::holds_alternative<std::string>(value)) return "expected string";
      const auto& s = std::get<std::string>(value);
      if (!spec.choices.empty() &&
          std::find(spec.choices.begin(), spec.choices.end(), s) == spec.choices.end()) {
        return "expected one of " + join(spec.choices, [](const std::string& c) { return c; }) +
               ", got '" + s + "'";
      }
      return {};
    }
    case ParamType::kDoubleList: {
      if (!std::holds_alternative<std::vector<double>>(value)) return "expected list of double";
      const auto& v = std::get<std::vector<double>>(value);
      if (spec.list_size && v.size() != *spec.list_size) {
        return "expected " + std::to_string(*spec.list_size) + " elements, got " + std::to_string(v.size());
      }
      for (std::size_t i = 0; i < v.size(); ++i) {
        if (auto e = range_error(v[i], spec); !e.empty()) return "element " + std::to_string(i) + ": " + e;
      }
      return {};
    }
    case ParamType::kStringList:
      if (!std::holds_alternative<std::vector<std::string>>(value)) return "expected list of string";
      if (spec.list_size && std::get<std::vector<std::string>>(value).size() != *spec.list_size) {
        return "expected " + std::to_string(*spec.list_size) + " elements, got " +
               std::to_string(std::get<std::vector<std::string>>(value).size());
      }
      return {};
  }
  return "unknown parameter type";
}

const ParamValue* Parameters::find(const std::string& name) const {
  auto it = values_.find(name);
  return it == values_.end() ? nullptr : &it->second;
}

const ParamValue& Parameters::at(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) throw std::out_of_range("no parameter '" + name + "'");
  return it->second;
}

bool Parameters::get_bool(const std::string& name) const { return std::get<bool>(at(name)); }
std::int64_t Parameters::get_int(const std::string& name) const { return std::get<std::int64_t>(at(name)); }
double Parameters::get_double(const std::string& name) const { return std::get<double>(at(name)); }
const std::string& Parameters::get_string(const std::string& name) const {
  return std::get<std::string>(at(name));
}
const std::vector<double>& Parameters::get_doubles(const std::string& name) const {
  return std::get<std::vector<double>>(at(name));
}
const std::vector<std::string>& Parameters::get_strings(const std::string& name) const {
  return std::get<std::vector<std::string>>(at(name));
}

std::vector<RuleViolation> check_rules(const std::vector<ParamRule>& rules, const Parameters& params,
                                       const PathResolver& resolve) {
  std::vector<RuleViolation> out;
  // A parameter without a value, or one an earlier rule refused, silences the rules that read it:
  // one mistake, one diagnostic.
  auto refused = [&](const std::string& name) {
    return !params.find(name) ||
           std::any_of(out.begin(), out.end(), [&](const RuleViolation& v) { return v.param == name; });
  };
  for (const auto& rule : rules) {
    if (refused(rule.param) || std::any_of(rule.reads.begin(), rule.reads.end(), refused)) continue;
    std::string found;
    try {
      found = rule.check(params, resolve);
    } catch (const std::exception& e) {
      found = e.what();
    }
    if (found.empty()) continue;
    out.push_back({rule.param, (rule.message.empty() ? std::string() : "expected " + rule.message + ", ") + found});
  }
  return out;
}

namespace {

// A number parameter as double, nullopt for any other type.
std::optional<double> number_of(const ParamValue& v) {
  if (const auto* d = std::get_if<double>(&v)) return *d;
  if (const auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  return std::nullopt;
}

// The length of a list parameter, nullopt for any other type.
std::optional<std::size_t> size_of(const ParamValue& v) {
  if (const auto* d = std::get_if<std::vector<double>>(&v)) return d->size();
  if (const auto* s = std::get_if<std::vector<std::string>>(&v)) return s->size();
  return std::nullopt;
}

std::string values_text(std::size_t n) { return std::to_string(n) + (n == 1 ? " value" : " values"); }

}  // namespace

ParamRule rule_less(std::string a, std::string b, std::string message) {
  ParamRule r;
  r.param = a;
  r.reads = {b};
  r.message = message.empty() ? a + " < " + b : std::move(message);
  r.check = [a, b](const Parameters& p, const PathResolver&) -> std::string {
    const auto x = number_of(*p.find(a));
    const auto y = number_of(*p.find(b));
    if (!x || !y) return "got a value that is not a number";
    if (*x < *y) return {};
    return "got " + a + " = " + number_text(*x) + " >= " + b + " = " + number_text(*y);
  };
  return r;
}

ParamRule rule_multiple_of(std::string a, std::size_t k, std::size_t min_groups, std::string message) {
  ParamRule r;
  r.param = a;
  r.message = message.empty() ? "a multiple of " + std::to_string(k) + " values" +
                                    (min_groups ? " (at least " + std::to_string(min_groups * k) + ")" : "")
                              : std::move(message);
  r.check = [a, k, min_groups](const Parameters& p, const PathResolver&) -> std::string {
    const auto n = size_of(*p.find(a));
    if (!n) return "got a value that is not a list";
    if (k > 0 && *n % k == 0 && *n / k >= min_groups) return {};
    return "got " + values_text(*n);
  };
  return r;
}

ParamRule rule_count_matches(std::string a, std::string b, std::size_t per, std::ptrdiff_t offset,
                             std::string message) {
  ParamRule r;
  r.param = a;
  r.reads = {b};
  r.message = std::move(message);
  r.check = [a, b, per, offset](const Parameters& p, const PathResolver&) -> std::string {
    const auto n = size_of(*p.find(a));
    const auto m = size_of(*p.find(b));
    if (!n || !m) return "got a value that is not a list";
    if (per == 0 || *m % per != 0) return {};  // a rule on b reports that
    const auto want = static_cast<std::ptrdiff_t>(*m / per) + offset;
    if (static_cast<std::ptrdiff_t>(*n) == want) return {};
    return "got " + values_text(*n) + " for " + values_text(*m) + " of " + b + " (expected " +
           std::to_string(std::max<std::ptrdiff_t>(want, 0)) + ")";
  };
  if (r.message.empty()) {
    r.message = "size(" + r.param + ") == size(" + b + ") / " + std::to_string(per) +
                (offset ? (offset > 0 ? " + " : " - ") + std::to_string(offset > 0 ? offset : -offset) : "");
  }
  return r;
}

}  // namespace selfmotion
