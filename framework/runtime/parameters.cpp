#include "selfmotion/runtime/parameters.hpp"

#include <algorithm>
#include <cmath>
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

}  // namespace selfmotion
