#include "selfmotion/runtime/manifest.hpp"

#include <algorithm>
#include <cctype>
#include <stdexcept>

namespace selfmotion {

const char* to_string(PluginKind kind) {
  return kind == PluginKind::kComponent ? "component" : "control_law";
}

namespace {
template <class List>
auto* find_named(const List& list, const std::string& name) {
  for (const auto& item : list) {
    if (item.name == name) return &item;
  }
  return static_cast<decltype(&list.front())>(nullptr);
}
}  // namespace

const PortSpec* PluginManifest::find_input(const std::string& port) const { return find_named(inputs, port); }
const PortSpec* PluginManifest::find_output(const std::string& port) const { return find_named(outputs, port); }
const ParamSpec* PluginManifest::find_param(const std::string& param) const { return find_named(params, param); }

ManifestBuilder::ManifestBuilder(std::string name, PluginKind kind, std::string description) {
  m_.name = std::move(name);
  m_.kind = kind;
  m_.description = std::move(description);
}

ManifestBuilder& ManifestBuilder::param(ParamSpec spec) {
  m_.params.push_back(std::move(spec));
  return *this;
}

ManifestBuilder& ManifestBuilder::param_double(std::string name, std::optional<double> def, double min,
                                               double max, std::string unit, std::string description) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::kDouble;
  if (def) s.default_value = *def;
  s.min = min;
  s.max = max;
  s.unit = std::move(unit);
  s.description = std::move(description);
  return param(std::move(s));
}

ManifestBuilder& ManifestBuilder::param_int(std::string name, std::optional<std::int64_t> def,
                                            std::int64_t min, std::int64_t max, std::string description) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::kInt;
  if (def) s.default_value = *def;
  s.min = static_cast<double>(min);
  s.max = static_cast<double>(max);
  s.description = std::move(description);
  return param(std::move(s));
}

ManifestBuilder& ManifestBuilder::param_bool(std::string name, std::optional<bool> def, std::string description) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::kBool;
  if (def) s.default_value = *def;
  s.description = std::move(description);
  return param(std::move(s));
}

ManifestBuilder& ManifestBuilder::param_string(std::string name, std::optional<std::string> def,
                                               std::vector<std::string> choices, std::string description) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::kString;
  if (def) s.default_value = *def;
  s.choices = std::move(choices);
  s.description = std::move(description);
  return param(std::move(s));
}

ManifestBuilder& ManifestBuilder::param_doubles(std::string name, std::optional<std::vector<double>> def,
                                                std::optional<std::size_t> size, double min, double max,
                                                std::string unit, std::string description) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::kDoubleList;
  if (def) s.default_value = *def;
  s.list_size = size;
  s.min = min;
  s.max = max;
  s.unit = std::move(unit);
  s.description = std::move(description);
  return param(std::move(s));
}

ManifestBuilder& ManifestBuilder::rule(ParamRule r) {
  if (!r.file_kind.empty()) {
    for (auto& p : m_.params) {
      if (p.name == r.param) p.file_kind = r.file_kind;
    }
  }
  m_.rules.push_back(std::move(r));
  return *this;
}

ManifestBuilder& ManifestBuilder::rule_less(std::string a, std::string b, std::string message) {
  return rule(selfmotion::rule_less(std::move(a), std::move(b), std::move(message)));
}

ManifestBuilder& ManifestBuilder::rule_multiple_of(std::string list, std::size_t k, std::size_t min_groups,
                                                   std::string message) {
  return rule(selfmotion::rule_multiple_of(std::move(list), k, min_groups, std::move(message)));
}

ManifestBuilder& ManifestBuilder::rule_count_matches(std::string list, std::string other, std::size_t per,
                                                     std::ptrdiff_t offset, std::string message) {
  return rule(selfmotion::rule_count_matches(std::move(list), std::move(other), per, offset, std::move(message)));
}

ManifestBuilder& ManifestBuilder::unit(std::string unit) {
  if (m_.params.empty()) throw std::logic_error(m_.name + ": unit(\"" + unit + "\") before any parameter");
  m_.params.back().unit = std::move(unit);
  return *this;
}

ManifestBuilder& ManifestBuilder::from_section(std::string entry) {
  if (m_.params.empty()) throw std::logic_error(m_.name + ": from_section(\"" + entry + "\") before any parameter");
  m_.params.back().section = std::move(entry);
  return *this;
}

ManifestBuilder& ManifestBuilder::simulation() {
  m_.simulation = true;
  return *this;
}

ManifestBuilder& ManifestBuilder::ground_truth() {
  if (m_.outputs.empty()) throw std::logic_error(m_.name + ": ground_truth() before any output");
  m_.outputs.back().ground_truth = true;
  return *this;
}

ManifestBuilder& ManifestBuilder::observer() {
  m_.observer = true;
  return *this;
}

ManifestBuilder& ManifestBuilder::diagnostic(std::string name, std::string unit, std::string description) {
  m_.diagnostics.push_back({std::move(name), std::move(unit), std::move(description)});
  return *this;
}

PluginManifest ManifestBuilder::build() const {
  if (!m_.diagnostics.empty() && m_.kind != PluginKind::kControlLaw)
    throw std::logic_error(m_.name + ": only a control law declares diagnostics");
  if (m_.diagnostics.size() > kMaxDiagnostics)
    throw std::logic_error(m_.name + ": " + std::to_string(m_.diagnostics.size()) + " diagnostics, at most " +
                           std::to_string(kMaxDiagnostics));
  for (std::size_t i = 0; i < m_.diagnostics.size(); ++i) {
    const std::string& n = m_.diagnostics[i].name;
    const bool word = !n.empty() && n.size() <= kMaxDiagnosticName && std::isalpha(static_cast<unsigned char>(n[0])) &&
                      std::all_of(n.begin(), n.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
    if (!word)
      throw std::logic_error(m_.name + ": diagnostic '" + n + "': expected 1-" + std::to_string(kMaxDiagnosticName) +
                             " of [A-Za-z0-9_], a letter first");
    for (std::size_t j = 0; j < i; ++j)
      if (m_.diagnostics[j].name == n) throw std::logic_error(m_.name + ": diagnostic '" + n + "' declared twice");
  }
  for (const auto& o : m_.outputs) {
    if (o.ground_truth && !m_.simulation)
      throw std::logic_error(m_.name + ": output '" + o.name + "' is ground truth, but the plugin is not simulation()");
  }
  if (m_.observer && !m_.outputs.empty())
    throw std::logic_error(m_.name + ": an observer() has no outputs, got '" + m_.outputs.front().name + "'");
  for (const auto& p : m_.params) {
    if (p.section.empty()) continue;
    const SectionEntry* entry = find_section_entry(p.section);
    if (!entry) throw std::logic_error(m_.name + ": parameter '" + p.name + "' takes unknown section entry '" + p.section + "'");
    if (entry->type != p.type)
      throw std::logic_error(m_.name + ": parameter '" + p.name + "' is " + to_string(p.type) + ", section entry '" +
                             p.section + "' is " + to_string(entry->type));
    if (entry->world && !m_.simulation)
      throw std::logic_error(m_.name + ": parameter '" + p.name + "' takes '" + p.section +
                             "', but only a simulation() plugin may read the world: section");
  }
  for (const auto& r : m_.rules) {
    if (!m_.find_param(r.param)) throw std::logic_error(m_.name + ": a rule names unknown parameter '" + r.param + "'");
    for (const auto& other : r.reads) {
      if (!m_.find_param(other)) throw std::logic_error(m_.name + ": a rule names unknown parameter '" + other + "'");
    }
  }
  return m_;
}

Status check_param_rules(const PluginManifest& manifest, const Parameters& params, const PathResolver& resolve) {
  const auto violations = check_rules(manifest.rules, params, resolve);
  if (violations.empty()) return Status::Ok();
  std::string reason;
  for (const auto& v : violations) reason += (reason.empty() ? "" : "; ") + v.str();
  return Status::Invalid(reason);
}

}  // namespace selfmotion
