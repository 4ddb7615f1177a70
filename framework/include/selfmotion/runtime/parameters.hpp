// Parameters: declared once in a plugin's manifest (name, type, default, range, description),
// checked by the graph validator before anything runs, read by the component in configure().
#pragma once

#include <cstdint>
#include <functional>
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
  // For strings naming a file: what the file is ("URDF", "arm geometry", "scene"); a rule of
  // the manifest opens and parses it (see ParamRule). Empty: not a file.
  std::string file_kind;
  // The graph section entry this parameter takes when the node does not set it ("robot.urdf", "robot.tip",
  // "robot.geometry", "robot.q0_deg", "world.scene", "known.fixtures"; graph.hpp). Empty: none.
  // Only a manifest marked simulation() may take a world.* entry (the truth firewall).
  std::string section;

  bool required() const { return !default_value.has_value(); }
};

// The entries of a graph's shared sections (robot:, world:, known:; graph.hpp) that a parameter
// may take (ParamSpec::section). `world` entries describe the simulated world: only simulation
// plugins may read them.
struct SectionEntry {
  const char* name;  // "robot.urdf"
  ParamType type;
  bool path;         // a file, resolved like path parameters
  bool world;
  const char* description;
};
const std::vector<SectionEntry>& section_entries();
const SectionEntry* find_section_entry(const std::string& name);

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
  // nullptr when the parameter has no value (e.g. the validator refused it).
  const ParamValue* find(const std::string& name) const;
  const std::map<std::string, ParamValue>& values() const { return values_; }

 private:
  const ParamValue& at(const std::string& name) const;
  std::map<std::string, ParamValue> values_;
};

// Turns a path parameter into a usable path (relative paths: from the graph file's folder, as
// Context::resolve_path does).
using PathResolver = std::function<std::string(const std::string&)>;

// A rule over several parameters of one node, or over a file a parameter names, declared in
// the manifest (ManifestBuilder::rule_*). The graph validator checks the rules after each
// parameter's own checks and reports a violation at the place of `param` in the graph; the
// runtime checks the same rules before configure() (Status::Invalid, exit code 2).
struct ParamRule {
  std::string param;               // reported at; the rule is skipped when it has no value
  std::vector<std::string> reads;  // the other parameters it reads; skipped when one has none
  std::string message;             // what it asks, in words: "d_lim < d_safe"
  std::string file_kind;           // a file check: what `param` names ("URDF"); empty otherwise
  // Empty when the rule holds, else what was found ("got 0.06 >= 0.05"; a file's own error).
  std::function<std::string(const Parameters&, const PathResolver&)> check;
};

struct RuleViolation {
  std::string param;
  std::string message;  // "expected d_lim < d_safe, got 0.06 >= 0.05"
  std::string str() const { return "parameter '" + param + "': " + message; }
};

// Checks every rule whose parameters all have values, in the rules' order, and returns the
// violations. A rule is skipped when a parameter it reports at or reads was refused by an earlier
// rule (declare a parameter's own rules before the rules that read it), so one mistake gives one
// diagnostic. A check that throws is a violation with the exception's text.
std::vector<RuleViolation> check_rules(const std::vector<ParamRule>& rules, const Parameters& params,
                                       const PathResolver& resolve);

// Rule shapes shared by the manifest builder (every one reported at `a`):
//   a < b                                       numbers
//   size(a) % k == 0 and size(a) / k >= min_groups   lists (groups of k values)
//   size(a) == size(b) / per + offset           lists (e.g. one duration per segment)
ParamRule rule_less(std::string a, std::string b, std::string message = {});
ParamRule rule_multiple_of(std::string a, std::size_t k, std::size_t min_groups = 0, std::string message = {});
ParamRule rule_count_matches(std::string a, std::string b, std::size_t per, std::ptrdiff_t offset,
                             std::string message = {});

}  // namespace selfmotion
