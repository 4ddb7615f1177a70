#include "plugin_markdown.hpp"

#include <cmath>

namespace selfmotion::cli {

namespace {

// A table cell: a '|' would end it, a line break would end the row.
std::string cell(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '|') out += "\\|";
    else if (c == '\n') out += ' ';
    else out += c;
  }
  return out;
}

std::string code(const std::string& text) { return "`" + text + "`"; }

// "JointState" of "selfmotion::msgs::JointState", as the pages name message types.
std::string short_type(const char* idl_name) {
  const std::string name = idl_name;
  const auto colon = name.rfind("::");
  return colon == std::string::npos ? name : name.substr(colon + 2);
}

std::string number(double v) { return to_string(ParamValue(v)); }

bool is_number_like(ParamType t) {
  return t == ParamType::kInt || t == ParamType::kDouble || t == ParamType::kDoubleList;
}

std::string default_cell(const ParamSpec& p) {
  std::string text = "required";
  if (p.default_value) {
    const bool plain = p.type == ParamType::kBool || p.type == ParamType::kInt || p.type == ParamType::kDouble;
    const std::string value = default_text(*p.default_value);
    text = plain || value == "\"\"" ? value : code(value);
  }
  if (!p.section.empty()) text += " (graph: " + code(p.section) + ")";
  return text;
}

// "[0.001, 10] m", ">= 0 ms", "3 values, each in [-1, 1]", "`udp`, `device`", "m"
std::string range_cell(const ParamSpec& p) {
  std::string range;
  if (is_number_like(p.type)) {
    // param_int's std::numeric_limits<std::int64_t>::max() (about 9.2e18) stands for no bound.
    const auto bounded = [](double v) { return std::isfinite(v) && std::abs(v) < 9e18; };
    const bool lo = bounded(p.min), hi = bounded(p.max);
    if (lo && hi) range = "[" + number(p.min) + ", " + number(p.max) + "]";
    else if (lo) range = ">= " + number(p.min);
    else if (hi) range = "<= " + number(p.max);
  }
  if (!p.choices.empty()) {
    for (const auto& c : p.choices) range += (range.empty() ? "" : ", ") + code(c);
  }
  if (p.type == ParamType::kDoubleList || p.type == ParamType::kStringList) {
    std::string count = p.list_size ? std::to_string(*p.list_size) + " values" : "";
    if (!range.empty()) range = (count.empty() ? "each in " : count + ", each in ") + range;
    else range = count;
  }
  if (!p.unit.empty()) range += (range.empty() ? "" : " ") + p.unit;
  return range;
}

}  // namespace

std::string default_text(const ParamValue& value) {
  if (const auto* s = std::get_if<std::string>(&value); s && s->empty()) return "\"\"";
  return to_string(value);
}

std::string parameters_markdown(const PluginManifest& m) {
  std::string out = "| parameter | default | range | description |\n|---|---|---|---|\n";
  for (const auto& p : m.params) {
    const std::string range = range_cell(p);
    out += "| " + code(p.name) + " | " + cell(default_cell(p)) + " |" + (range.empty() ? "" : " " + cell(range)) +
           " | " + cell(p.description) + " |\n";
  }
  return out;
}

std::string ports_markdown(const PluginManifest& m) {
  std::string out = "| port | direction | type | description |\n|---|---|---|---|\n";
  const auto row = [&out](const PortSpec& p, const char* direction) {
    out += "| " + code(p.name) + " | " + direction + " | " + short_type(p.type->name) + " | " + cell(p.description) +
           " |\n";
  };
  for (const auto& p : m.inputs) row(p, p.required ? "in, required" : "in, optional");
  for (const auto& p : m.outputs) row(p, p.ground_truth ? "out, ground truth" : "out");
  return out;
}

}  // namespace selfmotion::cli
