// Parameters: declared once in a plugin's manifest (name, type, default, range, description),
// checked by the graph validator before anything runs, read by the component in configure().
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace selfmotion {

enum class ParamType { kBool, kInt, kDouble, kString, kDoubleList, kStringList };

const char* to_string(ParamType type);

using ParamValue =
    std::variant<bool, std::int64_t, double, std::string, std::vector<double>, std::vector<std::string>>;

// Renders a value as YAML-compatible text ("1.5", "[1, 2]", "true").
std::string to_string(const ParamValue& value);

struct ParamSpec {
  std::string name;
  ParamType type = ParamType::kDouble;
  std::optional<ParamValue> default_value;  // none: the graph must set it
  double min = -std::numeric_limits<double>::infinity();  // for numbers and every list element
  double max = std::numeric_limits<double>::infinity();
  std::vector<std::string> choices;  // for strings: the allowed values (empty: any)
  std::optional<std::size_t> list_size;  // for lists: required length
  std::string unit;
  std::string description;

  bool required() const { return !default_value.has_value(); }
};

// Checks a value against its spec; returns an empty string when it fits, else the reason.
std::string check_param(const ParamSpec& spec, const ParamValue& value);

// The validated parameter set of one node: every declared parameter has a value.
class Parameters {
 public:
  Parameters() = default;
  explicit Parameters(std::map<std::string, ParamValue> values) : values_(std::move(values)) {}

  // Typed getters; throw std::out_of_range / std::bad_variant_access only on a programming
  // error (the validator guarantees every declared parameter is there with its type).
  bool get_bool(const std::string& name) const;
  std::int64_t get_int(const std::string& name) const;
  double get_double(const std::string& name) const;
  const std::string& get_string(const std::string& name) const;
  const std::vector<double>& get_doubles(const std::string& name) const;
  const std::vector<std::string>& get_strings(const std::string& name) const;

  bool has(const std::string& name) const { return values_.count(name) != 0; }
  const std::map<std::string, ParamValue>& values() const { return values_; }

 private:
  const ParamValue& at(const std::string& name) const;
  std::map<std::string, ParamValue> values_;
};

}  // namespace selfmotion
