// Checks a GraphSpec against the plugins' manifests before anything starts.
#include <filesystem>
#include <map>
#include <set>
#include <unordered_map>
#include <sstream>

#include "selfmotion/runtime/graph.hpp"

namespace selfmotion {

const ResolvedNode* ResolvedGraph::find(const std::string& name) const {
  if (index.size() == nodes.size()) {
    const auto it = index.find(name);
    if (it == index.end()) return nullptr;
    if (it->second < nodes.size() && nodes[it->second].spec->name == name) return &nodes[it->second];
  }
  for (const auto& n : nodes) {
    if (n.spec->name == name) return &n;
  }
  return nullptr;
}

namespace {

std::string describe(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a mapping";
  return "nothing";
}

// Converts a YAML value to the spec's type; an empty optional and `error` on a mismatch.
std::optional<ParamValue> convert(const ParamSpec& spec, const YAML::Node& n, std::string& error) {
  const std::string expected = std::string("expected ") + to_string(spec.type) + ", got " + describe(n);
  try {
    switch (spec.type) {
      case ParamType::kBool:
        if (n.IsScalar()) return ParamValue(n.as<bool>());
        break;
      case ParamType::kInt:
        if (n.IsScalar()) return ParamValue(n.as<std::int64_t>());
        break;
      case ParamType::kDouble:
        if (n.IsScalar()) return ParamValue(n.as<double>());
        break;
      case ParamType::kString:
        if (n.IsScalar()) return ParamValue(n.Scalar());
        break;
      case ParamType::kDoubleList:
        if (n.IsSequence()) {
          std::vector<double> v;
          for (const auto& e : n) v.push_back(e.as<double>());
          return ParamValue(std::move(v));
        }
        break;
      case ParamType::kStringList:
        if (n.IsSequence()) {
          std::vector<std::string> v;
          for (const auto& e : n) {
            if (!e.IsScalar()) throw YAML::Exception(e.Mark(), "element");
            v.push_back(e.Scalar());
          }
          return ParamValue(std::move(v));
        }
        break;
    }
  } catch (const YAML::Exception&) {
  }
  error = expected;
  return std::nullopt;
}

// Converts and checks `given` against the manifest's schema; the defaults fill the rest.
Parameters resolve_params(const std::string& owner, const std::map<std::string, ParamEntry>& given,
                          const SourceLocation& owner_where, const PluginManifest& m, Diagnostics& diag) {
  std::map<std::string, ParamValue> values;
  for (const auto& [name, entry] : given) {
    const ParamSpec* spec = m.find_param(name);
    if (!spec) {
      std::string known;
      for (const auto& p : m.params) known += (known.empty() ? "" : ", ") + p.name;
      diag.error(entry.where, owner + ": unknown parameter '" + name + "' of plugin '" + m.name +
                                  "' (known: " + (known.empty() ? "none" : known) + ")");
      continue;
    }
    std::string error;
    auto value = convert(*spec, entry.value, error);
    if (value) error = check_param(*spec, *value);
    if (!error.empty()) {
      diag.error(entry.where, owner + " parameter '" + name + "': " + error);
      continue;
    }
    values[name] = std::move(*value);
  }
  for (const auto& spec : m.params) {
    if (values.count(spec.name) || given.count(spec.name)) continue;
    if (spec.required()) {
      const std::string section =
          spec.section.empty() ? "" : "; or the graph's " + spec.section.substr(0, spec.section.find('.')) + ": " +
                                          spec.section.substr(spec.section.find('.') + 1);
      diag.error(owner_where, owner + ": missing required parameter '" + spec.name + "' (" + to_string(spec.type) +
                                  ": " + spec.description + section + ")");
    } else {
      values[spec.name] = *spec.default_value;
    }
  }
  return Parameters(std::move(values));
}

// Each violation at its parameter's place (the node's or law's place for a default), naming
// where the other parameters the rule reads were given, e.g. "(d_safe at g.yaml:5:36)": a
// conflict between an included file and an override shows both places.
void report_violations(const std::string& owner, const std::vector<ParamRule>& rules,
                       const std::vector<RuleViolation>& violations, const std::map<std::string, ParamEntry>& given,
                       const SourceLocation& owner_where, Diagnostics& diag) {
  for (const auto& v : violations) {
    const auto it = given.find(v.param);
    std::string others;
    for (const auto& r : rules) {
      if (r.param != v.param) continue;
      for (const auto& other : r.reads) {
        const auto o = given.find(other);
        if (o == given.end() || others.find("'" + other + "'") != std::string::npos) continue;
        others += (others.empty() ? " ('" : ", '") + other + "' at " + o->second.where.str();
      }
    }
    if (!others.empty()) others += ")";
    diag.error(it != given.end() ? it->second.where : owner_where,
               owner + " parameter '" + v.param + "'" + (it != given.end() ? "" : " (default)") + ": " + v.message +
                   others);
  }
}

// The truth firewall: the world: file (the section's, and whatever the simulation nodes read
// through their world.* parameters) may reach no control-side node, neither through a section
// nor through a parameter naming the same file.
void check_truth_firewall(const GraphSpec& graph, const ResolvedGraph& resolved, Diagnostics& diag) {
  namespace fs = std::filesystem;
  auto canonical = [&graph](const std::string& p) {
    const std::string path = resolve_graph_path(graph, p);
    std::error_code ec;
    const fs::path c = fs::weakly_canonical(path, ec);
    return ec ? path : c.string();
  };
  std::map<std::string, std::string> world;  // canonical path -> as written
  if (const auto it = graph.sections.find("world.scene");
      it != graph.sections.end() && it->second.value.IsScalar() && !it->second.value.Scalar().empty()) {
    world.emplace(canonical(it->second.value.Scalar()), resolve_graph_path(graph, it->second.value.Scalar()));
  }
  for (const auto& r : resolved.nodes) {
    if (!r.library || !r.library->manifest().simulation) continue;
    for (const auto& spec : r.library->manifest().params) {
      if (spec.section.rfind("world.", 0) != 0) continue;
      const ParamValue* v = r.params.find(spec.name);
      if (const auto* text = v ? std::get_if<std::string>(v) : nullptr; text && !text->empty()) {
        world.emplace(canonical(*text), resolve_graph_path(graph, *text));
      }
    }
  }
  if (world.empty()) return;
  auto check = [&](const std::string& owner, const std::map<std::string, ParamEntry>& given) {
    for (const auto& [name, entry] : given) {
      std::vector<std::string> values;
      if (entry.value.IsScalar()) {
        values.push_back(entry.value.Scalar());
      } else if (entry.value.IsSequence()) {
        for (const auto& e : entry.value) {
          if (e.IsScalar()) values.push_back(e.Scalar());
        }
      }
      for (const auto& v : values) {
        if (v.empty()) continue;
        const auto hit = world.find(canonical(v));
        if (hit == world.end()) continue;
        diag.error(entry.where, owner + " parameter '" + name + "' reads the world: file '" + hit->second +
                                    "', but the node is on the control side: the simulated world reaches it only "
                                    "through sensors, or through fixtures declared under known: in a file of their own");
      }
    }
  };
  for (const auto& r : resolved.nodes) {
    if (!r.library || r.library->manifest().simulation) continue;
    const std::string owner = "node '" + r.spec->name + "' (plugin '" + r.spec->plugin + "')";
    check(owner, effective_params(graph, r.spec->params, r.library->manifest()));
    for (const auto& law : r.laws) {
      if (!law.library) continue;
      for (const auto& h : r.spec->laws) {
        if (h.plugin == law.name) check(owner + " law '" + law.name + "'", effective_params(graph, h.params, law.library->manifest()));
      }
    }
  }
}

}  // namespace

std::map<std::string, ParamEntry> effective_params(const GraphSpec& graph, const std::map<std::string, ParamEntry>& own,
                                                   const PluginManifest& manifest) {
  std::map<std::string, ParamEntry> out = own;
  for (const auto& spec : manifest.params) {
    if (spec.section.empty() || out.count(spec.name)) continue;
    if (const auto it = graph.sections.find(spec.section); it != graph.sections.end()) out[spec.name] = it->second;
  }
  return out;
}

std::string resolve_graph_path(const GraphSpec& graph, const std::string& path) {
  if (path.empty() || path.front() == '/') return path;
  return (std::filesystem::path(graph.file).parent_path() / path).lexically_normal().string();
}

void check_node_rules(const GraphSpec& graph, const ResolvedNode& node, Diagnostics& diag) {
  const PathResolver resolve = [&graph](const std::string& p) { return resolve_graph_path(graph, p); };
  const std::string owner = "node '" + node.spec->name + "'";
  if (node.library) {
    const auto& rules = node.library->manifest().rules;
    report_violations(owner, rules, check_rules(rules, node.params, resolve),
                      effective_params(graph, node.spec->params, node.library->manifest()), node.spec->where, diag);
  }
  for (const auto& law : node.laws) {
    if (!law.library) continue;
    const HostedSpec* hosted = nullptr;
    for (const auto& h : node.spec->laws) {
      if (h.plugin == law.name) hosted = &h;
    }
    static const std::map<std::string, ParamEntry> kNone;
    const auto& rules = law.library->manifest().rules;
    report_violations(owner + " law '" + law.name + "'", rules, check_rules(rules, law.params, resolve),
                      hosted ? hosted->params : kNone, hosted ? hosted->where : node.spec->where, diag);
  }
}

ResolvedGraph validate_graph(const GraphSpec& graph, const PluginRegistry& plugins, Diagnostics& diag) {
  ResolvedGraph resolved;
  resolved.spec = &graph;
  if (graph.nodes.empty()) diag.error({graph.file, 1, 1}, "the graph has no nodes");

  for (const auto& node : graph.nodes) {
    if (!node.host.empty() && !graph.find_host(node.host)) {
      diag.error(node.host_where, "node '" + node.name + "': unknown host '" + node.host + "'" +
                                      (graph.hosts.empty() ? " (the graph has no hosts: section)" : ""));
    }
    if (node.plugin.empty()) {
      diag.error(node.where, "node '" + node.name + "': missing plugin:");
      continue;
    }
    std::string error;
    auto lib = plugins.find(node.plugin, PluginKind::kComponent, error);
    if (!lib) {
      diag.error(node.plugin_where, "node '" + node.name + "': " + error);
      continue;
    }
    const PluginManifest& m = lib->manifest();
    if (node.rate_hz > 0 && !node.trigger.empty()) {
      diag.error(node.rate_where, "node '" + node.name + "': give either rate: or trigger:, not both");
    } else if (node.rate_hz <= 0 && node.trigger.empty()) {
      diag.error(node.where, "node '" + node.name + "': needs rate: (periodic) or trigger: (input-driven)");
    }
    if (node.timeout_s > 0 && (node.trigger.empty() || node.dispatch == Dispatch::kInline)) {
      diag.error(node.timeout_where, "node '" + node.name + "': timeout_ms needs trigger: with dispatch: thread");
    }
    for (const auto& t : node.trigger) {
      if (!m.find_input(t)) {
        diag.error(node.trigger_where, "node '" + node.name + "': trigger '" + t + "' is not an input of plugin '" +
                                           m.name + "'");
      }
    }
    ResolvedNode r;
    r.spec = &node;
    r.library = lib;
    r.params = resolve_params("node '" + node.name + "'", effective_params(graph, node.params, m), node.where, m, diag);
    for (const auto& law : node.laws) {
      std::string law_error;
      auto law_lib = plugins.find(law.plugin, PluginKind::kControlLaw, law_error);
      if (!law_lib) {
        diag.error(law.where, "node '" + node.name + "' laws: " + law_error);
        continue;
      }
      const std::string owner = "node '" + node.name + "' law '" + law.plugin + "'";
      r.laws.push_back({law.plugin, law_lib,
                        resolve_params(owner, effective_params(graph, law.params, law_lib->manifest()), law.where,
                                       law_lib->manifest(), diag)});
    }
    check_node_rules(graph, r, diag);
    resolved.index.emplace(node.name, resolved.nodes.size());
    resolved.nodes.push_back(std::move(r));
  }

  std::unordered_map<std::string, SourceLocation> wired;  // "node.port" of inputs -> first connection
  wired.reserve(graph.connections.size());
  for (const auto& c : graph.connections) {
    const ResolvedNode* from = resolved.find(c.from.node);
    const ResolvedNode* to = resolved.find(c.to.node);
    if (!graph.find_node(c.from.node)) diag.error(c.from_where, "connection: unknown node '" + c.from.node + "'");
    if (!graph.find_node(c.to.node)) diag.error(c.to_where, "connection: unknown node '" + c.to.node + "'");
    const PortSpec* out = from ? from->library->manifest().find_output(c.from.port) : nullptr;
    const PortSpec* in = to ? to->library->manifest().find_input(c.to.port) : nullptr;
    if (from && !out) {
      diag.error(c.from_where, "connection: node '" + c.from.node + "' (plugin '" + from->spec->plugin +
                                   "') has no output port '" + c.from.port + "'");
    }
    if (to && !in) {
      diag.error(c.to_where, "connection: node '" + c.to.node + "' (plugin '" + to->spec->plugin +
                                 "') has no input port '" + c.to.port + "'");
    }
    if (out && in && out->type != in->type) {
      diag.error(c.where, "connection " + c.from.node + "." + c.from.port + " -> " + c.to.node + "." + c.to.port +
                              ": type mismatch: output is " + out->type->name + ", input expects " + in->type->name);
    }
    // The truth firewall for ports: the simulation's ground truth reaches simulation nodes and
    // observers (which judge or record a run) only.
    if (out && in && out->ground_truth && to && !to->library->manifest().simulation &&
        !to->library->manifest().observer) {
      diag.error(c.where, "connection " + c.from.node + "." + c.from.port + " -> " + c.to.node + "." + c.to.port +
                              ": '" + c.from.port + "' is the simulation's ground truth, and node '" + c.to.node +
                              "' (plugin '" + to->spec->plugin +
                              "') is on the control side: only simulation nodes and observers (a task monitor, a "
                              "recorder) may read it");
    }
    const std::string key = c.to.node + "." + c.to.port;
    if (auto seen = wired.find(key); seen != wired.end()) {
      diag.error(c.where, "input " + key + " is wired twice (first at " + seen->second.str() + ")");
    } else {
      wired[key] = c.where;
    }
  }

  check_truth_firewall(graph, resolved, diag);

  for (const auto& r : resolved.nodes) {
    for (const auto& in : r.library->manifest().inputs) {
      if (in.required && !wired.count(r.spec->name + "." + in.name)) {
        diag.error(r.spec->where, "node '" + r.spec->name + "': required input '" + in.name + "' (" + in.type->name +
                                      ") is not connected");
      }
    }
  }
  return resolved;
}

std::string to_dot(const GraphSpec& graph, const ResolvedGraph& resolved) {
  std::ostringstream s;
  s << "digraph \"" << graph.name << "\" {\n  rankdir=LR;\n  node [shape=box, style=rounded];\n";
  std::map<std::string, std::vector<const NodeSpec*>> by_host;
  for (const auto& n : graph.nodes) by_host[graph.host_of(n)].push_back(&n);
  int cluster = 0;
  for (const auto& [host, nodes] : by_host) {
    s << "  subgraph cluster_" << cluster++ << " {\n    label=\"host: " << host << "\";\n";
    for (const auto* n : nodes) {
      const std::string activation =
          n->rate_hz > 0 ? std::to_string(static_cast<int>(n->rate_hz)) + " Hz" : "triggered";
      s << "    \"" << n->name << "\" [label=\"" << n->name << "\\n(" << n->plugin << ", " << activation << ")\"];\n";
    }
    s << "  }\n";
  }
  for (const auto& c : graph.connections) {
    std::string type;
    if (const auto* from = resolved.find(c.from.node)) {
      if (const auto* p = from->library->manifest().find_output(c.from.port)) type = p->type->name;
    }
    const auto pos = type.rfind("::");
    if (pos != std::string::npos) type = type.substr(pos + 2);
    s << "  \"" << c.from.node << "\" -> \"" << c.to.node << "\" [label=\"" << c.from.port << " -> " << c.to.port
      << (type.empty() ? "" : "\\n" + type) << "\"];\n";
  }
  s << "}\n";
  return s.str();
}

}  // namespace selfmotion
