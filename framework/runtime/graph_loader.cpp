// Reads graph files into a GraphSpec: structure, includes and overrides, with the place of
// every entry kept for the validator's messages.
#include <algorithm>
#include <filesystem>
#include <ios>
#include <set>
#include <unordered_map>

#include "graph_hosts.hpp"
#include "selfmotion/runtime/graph.hpp"

namespace selfmotion {

namespace fs = std::filesystem;

std::string SourceLocation::str() const {
  if (line <= 0) return file;
  return file + ":" + std::to_string(line) + ":" + std::to_string(column);
}

void Diagnostics::error(const SourceLocation& where, std::string message) {
  list_.push_back({where, std::move(message)});
}

std::string Diagnostics::str() const {
  std::string out;
  for (const auto& d : list_) out += d.str() + "\n";
  return out;
}

const NodeSpec* GraphSpec::find_node(const std::string& n) const {
  // The index follows `nodes` as it grows (rebuilt when the size changed); a hit is checked
  // against the node itself, so a stale entry falls back to a rebuild, never a wrong node.
  auto lookup = [&]() -> const NodeSpec* {
    const auto it = node_index_.find(n);
    if (it == node_index_.end()) return nullptr;
    return it->second < nodes.size() && nodes[it->second].name == n ? &nodes[it->second] : nullptr;
  };
  if (node_index_.size() == nodes.size()) {
    if (const NodeSpec* hit = lookup()) return hit;
    if (!node_index_.count(n)) return nullptr;
  }
  node_index_.clear();
  node_index_.reserve(nodes.size());
  for (std::size_t i = 0; i < nodes.size(); ++i) node_index_.emplace(nodes[i].name, i);
  if (node_index_.size() != nodes.size()) {  // duplicate names (not from the loader): first wins, linear
    for (const auto& node : nodes) {
      if (node.name == n) return &node;
    }
    return nullptr;
  }
  return lookup();
}
NodeSpec* GraphSpec::find_node(const std::string& n) {
  return const_cast<NodeSpec*>(static_cast<const GraphSpec*>(this)->find_node(n));
}
const HostSpec* GraphSpec::find_host(const std::string& n) const {
  for (const auto& host : hosts) {
    if (host.name == n) return &host;
  }
  return nullptr;
}
const std::string& GraphSpec::host_of(const NodeSpec& node) const {
  static const std::string kLocal = "local";
  if (!node.host.empty()) return node.host;
  return hosts.empty() ? kLocal : hosts.front().name;
}

namespace {

class FileReader {
 public:
  FileReader(GraphSpec& graph, Diagnostics& diag) : g_(graph), diag_(diag) {}

  void read(const std::string& file, const SourceLocation& included_from, std::vector<std::string>& stack);

 private:
  SourceLocation at(const YAML::Node& n) const {
    const YAML::Mark m = n.Mark();
    if (m.line < 0) return {file_, 1, 1};
    return {file_, m.line + 1, m.column + 1};
  }
  void error(const YAML::Node& n, std::string msg) { diag_.error(at(n), std::move(msg)); }

  bool scalar_string(const YAML::Node& n, const std::string& what, std::string& out);
  bool number(const YAML::Node& n, const std::string& what, double& out);
  void check_keys(const YAML::Node& map, const std::string& what, const std::set<std::string>& allowed);

  void read_hosts(const YAML::Node& hosts);
  void read_section(const std::string& section, const YAML::Node& body);
  void read_nodes(const YAML::Node& nodes);
  void read_node(NodeSpec& node, const YAML::Node& body);
  void read_connections(const YAML::Node& list);
  bool read_endpoint(const YAML::Node& n, const std::string& text, Endpoint& out);
  void read_qos(const YAML::Node& n, QosSpec& out);

  GraphSpec& g_;
  Diagnostics& diag_;
  std::string file_;
  // Hash lookups, so that reading is linear in the graph's size: node name -> index in g_.nodes,
  // "node.port" of an input -> indices in g_.connections of the connections wiring it.
  std::unordered_map<std::string, std::size_t> node_at_;
  std::unordered_map<std::string, std::vector<std::size_t>> input_wired_at_;
};

bool FileReader::scalar_string(const YAML::Node& n, const std::string& what, std::string& out) {
  if (!n.IsScalar()) {
    error(n, what + ": expected a string");
    return false;
  }
  out = n.Scalar();
  return true;
}

bool FileReader::number(const YAML::Node& n, const std::string& what, double& out) {
  try {
    if (n.IsScalar()) {
      out = n.as<double>();
      return true;
    }
  } catch (const YAML::Exception&) {
  }
  error(n, what + ": expected a number, got '" + (n.IsScalar() ? n.Scalar() : std::string("a collection")) + "'");
  return false;
}

void FileReader::check_keys(const YAML::Node& map, const std::string& what, const std::set<std::string>& allowed) {
  for (auto it = map.begin(); it != map.end(); ++it) {
    const std::string key = it->first.Scalar();
    if (!allowed.count(key)) {
      std::string known;
      for (const auto& k : allowed) known += (known.empty() ? "" : ", ") + k;
      error(it->first, "unknown key '" + key + "' in " + what + " (expected one of: " + known + ")");
    }
  }
}

void FileReader::read(const std::string& file, const SourceLocation& included_from, std::vector<std::string>& stack) {
  const std::string saved_file = file_;
  file_ = file;
  YAML::Node root;
  auto unreadable = [&] {
    diag_.error(included_from.file.empty() ? SourceLocation{file, 0, 0} : included_from,
                "cannot read graph file '" + file + "'");
    file_ = saved_file;
  };
  // A folder (`include: .`) opens, then throws from yaml-cpp's first read, leaking its buffer.
  if (std::error_code ec; fs::is_directory(file, ec)) return unreadable();
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    return unreadable();
  } catch (const std::ios_base::failure&) {  // any other read error
    return unreadable();
  } catch (const YAML::ParserException& e) {
    diag_.error({file, e.mark.line + 1, e.mark.column + 1}, "YAML syntax: " + e.msg);
    file_ = saved_file;
    return;
  }
  if (!root.IsMap()) {
    diag_.error({file, 1, 1}, "a graph file must be a mapping with nodes: and connections:");
    file_ = saved_file;
    return;
  }
  check_keys(root, "the graph",
             {"graph", "include", "clock", "domain", "lock_memory", "hosts", "security", "robot", "world", "known", "nodes",
              "connections"});

  if (const auto inc = root["include"]) {
    std::vector<YAML::Node> items;
    if (inc.IsSequence()) {
      for (const auto& i : inc) items.push_back(i);
    } else {
      items.push_back(inc);
    }
    for (const auto& item : items) {
      std::string rel;
      if (!scalar_string(item, "include", rel)) continue;
      const std::string path = (fs::path(file).parent_path() / rel).lexically_normal().string();
      if (std::find(stack.begin(), stack.end(), path) != stack.end()) {
        error(item, "include cycle: '" + path + "' includes itself");
        continue;
      }
      stack.push_back(path);
      const SourceLocation from = at(item);
      read(path, from, stack);
      file_ = file;
      stack.pop_back();
    }
  }

  if (const auto n = root["graph"]) scalar_string(n, "graph", g_.name);
  if (const auto n = root["clock"]) {
    std::string c;
    if (scalar_string(n, "clock", c)) {
      if (c == "realtime") g_.clock = ClockMode::kRealtime;
      else if (c == "lockstep") g_.clock = ClockMode::kLockstep;
      else error(n, "clock: expected realtime or lockstep, got '" + c + "'");
    }
  }
  if (const auto n = root["domain"]) {
    double d = 0;
    if (number(n, "domain", d)) {
      if (d < 0 || d > 230 || d != static_cast<int>(d)) error(n, "domain: expected an integer in [0, 230]");
      else g_.domain = static_cast<int>(d);
    }
  }
  if (const auto n = root["lock_memory"]) {
    try {
      g_.lock_memory = n.as<bool>();
    } catch (const YAML::Exception&) {
      error(n, "lock_memory: expected true or false");
    }
  }
  if (const auto n = root["security"]) g_.security = detail::parse_security(n, "security", file_, diag_);
  if (const auto n = root["hosts"]) read_hosts(n);
  for (const char* section : {"robot", "world", "known"}) {
    if (const auto n = root[section]) read_section(section, n);
  }
  if (const auto n = root["nodes"]) read_nodes(n);
  if (const auto n = root["connections"]) read_connections(n);
  file_ = saved_file;
}

void FileReader::read_hosts(const YAML::Node& hosts) {
  if (!hosts.IsMap()) return error(hosts, "hosts: expected a mapping of host names");
  for (auto it = hosts.begin(); it != hosts.end(); ++it) {
    const std::string name = it->first.Scalar();
    if (!it->second.IsNull() && !it->second.IsMap()) {
      error(it->second, "host '" + name + "': expected a mapping of network settings");
      continue;
    }
    if (it->second.IsMap()) {
      check_keys(it->second, "host '" + name + "'",
                 {"address", "interface", "peers", "multicast", "partitions", "security", "domain", "lease_ms",
                  "max_participants"});
    }
    HostSpec* existing = nullptr;
    for (auto& h : g_.hosts) {
      if (h.name == name) existing = &h;
    }
    if (!existing) {
      existing = &g_.hosts.emplace_back();
      existing->name = name;
      existing->settings = it->second;
      existing->where = at(it->first);
    } else {
      existing->settings = it->second;
    }
    detail::parse_host_settings(*existing, it->second, file_, diag_);
  }
}

void FileReader::read_section(const std::string& section, const YAML::Node& body) {
  if (body.IsNull()) return;
  std::set<std::string> keys;
  for (const auto& e : section_entries()) {
    const std::string name = e.name;
    if (name.compare(0, section.size() + 1, section + ".") == 0) keys.insert(name.substr(section.size() + 1));
  }
  if (!body.IsMap()) {
    std::string known;
    for (const auto& k : keys) known += (known.empty() ? "" : ", ") + k;
    return error(body, section + ": expected a mapping with " + known);
  }
  check_keys(body, section + ":", keys);
  for (auto it = body.begin(); it != body.end(); ++it) {
    const std::string key = it->first.Scalar();
    if (!keys.count(key)) continue;
    const std::string name = section + "." + key;
    YAML::Node value = it->second;
    // A file named in an included graph is taken from that graph's folder (unlike a node
    // parameter, which is taken from the top graph's): the value is rewritten relative to the
    // top graph's folder, so an included robot: or world: keeps naming the same files.
    const SectionEntry* entry = find_section_entry(name);
    if (entry && entry->path && value.IsScalar() && !value.Scalar().empty() && value.Scalar().front() != '/' &&
        fs::path(file_).lexically_normal() != fs::path(g_.file).lexically_normal()) {
      const fs::path written = (fs::path(file_).parent_path() / value.Scalar()).lexically_normal();
      const fs::path top = fs::path(g_.file).parent_path().empty() ? fs::path(".") : fs::path(g_.file).parent_path();
      fs::path rel = written.lexically_relative(top.lexically_normal());
      if (rel.empty()) rel = fs::absolute(written).lexically_normal();
      value = YAML::Node(rel.string());
    }
    g_.sections[name] = ParamEntry{value, at(it->second)};
  }
}

void FileReader::read_nodes(const YAML::Node& nodes) {
  if (!nodes.IsMap()) return error(nodes, "nodes: expected a mapping of node names");
  g_.nodes.reserve(g_.nodes.size() + nodes.size());  // no reallocation (a copy of every node) on the way
  node_at_.reserve(g_.nodes.size() + nodes.size());
  std::unordered_map<std::string, SourceLocation> in_this_file;
  in_this_file.reserve(nodes.size());
  for (auto it = nodes.begin(); it != nodes.end(); ++it) {
    const std::string name = it->first.Scalar();
    const SourceLocation where = at(it->first);
    if (auto seen = in_this_file.find(name); seen != in_this_file.end()) {
      diag_.error(where, "duplicate node '" + name + "' (first defined at " + seen->second.str() + ")");
      continue;
    }
    in_this_file[name] = where;
    if (name.empty() || name.find_first_of("./ \t") != std::string::npos) {
      diag_.error(where, "node name '" + name + "': expected letters, digits, '_' or '-'");
      continue;
    }
    if (name == "robot" || name == "world" || name == "known") {
      diag_.error(where, "node name '" + name + "' is reserved for the graph's " + name + ": section");
      continue;
    }
    if (!it->second.IsMap()) {
      error(it->second, "node '" + name + "': expected a mapping with plugin:");
      continue;
    }
    NodeSpec* node = nullptr;  // defined by an included file: this one overrides it
    if (auto at = node_at_.find(name); at != node_at_.end()) {
      node = &g_.nodes[at->second];
    } else {
      node_at_.emplace(name, g_.nodes.size());
      g_.nodes.push_back({});
      node = &g_.nodes.back();
      node->name = name;
      node->where = where;
    }
    read_node(*node, it->second);
  }
}

void FileReader::read_node(NodeSpec& node, const YAML::Node& body) {
  const std::string what = "node '" + node.name + "'";
  check_keys(body, what,
             {"plugin", "host", "rate", "trigger", "timeout_ms", "dispatch", "log_level", "realtime", "params", "laws"});
  if (const auto n = body["plugin"]) {
    if (scalar_string(n, what + " plugin", node.plugin)) node.plugin_where = at(n);
  }
  if (const auto n = body["host"]) {
    if (scalar_string(n, what + " host", node.host)) node.host_where = at(n);
  }
  // Activation (rate | trigger, timeout_ms) is overridden as a whole by a file that sets any of it.
  if (body["rate"] || body["trigger"] || body["timeout_ms"]) {
    node.rate_hz = 0;
    node.trigger.clear();
    node.timeout_s = 0;
  }
  if (const auto n = body["rate"]) {
    double r = 0;
    if (number(n, what + " rate", r)) {
      if (!(r > 0 && r <= 100000)) error(n, what + " rate: expected a rate in (0, 100000] Hz, got " + n.Scalar());
      else node.rate_hz = r;
      node.rate_where = at(n);
    }
  }
  if (const auto n = body["trigger"]) {
    node.trigger.clear();
    node.trigger_where = at(n);
    if (n.IsScalar()) {
      node.trigger.push_back(n.Scalar());
    } else if (n.IsSequence()) {
      for (const auto& t : n) {
        std::string port;
        if (scalar_string(t, what + " trigger", port)) node.trigger.push_back(port);
      }
    } else {
      error(n, what + " trigger: expected an input port name or a list of them");
    }
  }
  if (const auto n = body["timeout_ms"]) {
    double t = 0;
    if (number(n, what + " timeout_ms", t)) {
      if (!(t > 0)) error(n, what + " timeout_ms: expected a positive duration");
      else node.timeout_s = t * 1e-3;
      node.timeout_where = at(n);
    }
  }
  if (const auto n = body["dispatch"]) {
    std::string d;
    if (scalar_string(n, what + " dispatch", d)) {
      if (d == "thread") node.dispatch = Dispatch::kThread;
      else if (d == "inline") node.dispatch = Dispatch::kInline;
      else error(n, what + " dispatch: expected thread or inline, got '" + d + "'");
    }
  }
  if (const auto n = body["log_level"]) {
    static const std::set<std::string> kLevels = {"trace", "debug", "info", "warn", "error", "critical", "off"};
    std::string level;
    if (scalar_string(n, what + " log_level", level)) {
      if (!kLevels.count(level)) error(n, what + " log_level: expected trace, debug, info, warn, error, critical or off");
      else node.log_level = level;
    }
  }
  if (const auto n = body["realtime"]) {
    if (!n.IsMap()) {
      error(n, what + " realtime: expected a mapping with priority: and/or cpu:");
    } else {
      check_keys(n, what + " realtime", {"priority", "cpu"});
      double v = 0;
      if (const auto p = n["priority"]; p && number(p, what + " realtime priority", v)) {
        if (v < 1 || v > 99 || v != static_cast<int>(v)) error(p, what + " realtime priority: expected an integer in [1, 99]");
        else node.realtime.priority = static_cast<int>(v);
      }
      if (const auto c = n["cpu"]; c && number(c, what + " realtime cpu", v)) {
        if (v < 0 || v > 1023 || v != static_cast<int>(v)) error(c, what + " realtime cpu: expected a CPU index >= 0");
        else node.realtime.cpu = static_cast<int>(v);
      }
    }
  }
  if (const auto n = body["laws"]) {
    if (!n.IsMap()) {
      error(n, what + " laws: expected a mapping of control-law plugin names to their parameters");
    } else {
      for (auto it = n.begin(); it != n.end(); ++it) {
        const std::string law = it->first.Scalar();
        if (!it->second.IsNull() && !it->second.IsMap()) {
          error(it->second, what + " law '" + law + "': expected a mapping of parameters");
          continue;
        }
        HostedSpec* spec = nullptr;
        for (auto& h : node.laws) {
          if (h.plugin == law) spec = &h;
        }
        if (!spec) {
          node.laws.push_back({law, {}, at(it->first)});
          spec = &node.laws.back();
        }
        for (auto p = it->second.begin(); p != it->second.end(); ++p) {
          spec->params[p->first.Scalar()] = ParamEntry{p->second, at(p->second)};
        }
      }
    }
  }
  if (const auto n = body["params"]) {
    if (!n.IsMap()) {
      error(n, what + " params: expected a mapping of parameter names");
    } else {
      for (auto it = n.begin(); it != n.end(); ++it) {
        node.params[it->first.Scalar()] = ParamEntry{it->second, at(it->second)};
      }
    }
  }
}

bool FileReader::read_endpoint(const YAML::Node& n, const std::string& text, Endpoint& out) {
  const auto dot = text.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == text.size()) {
    error(n, "connection endpoint '" + text + "': expected NODE.PORT");
    return false;
  }
  out.node = text.substr(0, dot);
  out.port = text.substr(dot + 1);
  return true;
}

void FileReader::read_qos(const YAML::Node& n, QosSpec& out) {
  out.where = at(n);
  if (!n.IsMap()) return error(n, "qos: expected a mapping");
  check_keys(n, "qos", {"reliability", "depth", "deadline_ms", "liveliness_ms", "durability"});
  if (const auto r = n["reliability"]) {
    const std::string v = r.IsScalar() ? r.Scalar() : "";
    if (v == "reliable") out.qos.reliability = dds::Reliability::kReliable;
    else if (v == "best_effort") out.qos.reliability = dds::Reliability::kBestEffort;
    else error(r, "qos reliability: expected reliable or best_effort, got '" + v + "'");
  }
  double v = 0;
  if (const auto d = n["depth"]; d && number(d, "qos depth", v)) {
    if (v < 1 || v > 10000 || v != static_cast<int>(v)) error(d, "qos depth: expected an integer in [1, 10000]");
    else out.qos.depth = static_cast<int>(v);
  }
  if (const auto d = n["deadline_ms"]; d && number(d, "qos deadline_ms", v)) {
    if (!(v > 0)) error(d, "qos deadline_ms: expected a positive duration");
    else out.qos.deadline_s = v * 1e-3;
  }
  if (const auto d = n["liveliness_ms"]; d && number(d, "qos liveliness_ms", v)) {
    if (!(v > 0)) error(d, "qos liveliness_ms: expected a positive duration");
    else out.qos.liveliness_s = v * 1e-3;
  }
  if (const auto d = n["durability"]) {
    const std::string s = d.IsScalar() ? d.Scalar() : "";
    if (s == "volatile") out.qos.transient_local = false;
    else if (s == "transient_local") out.qos.transient_local = true;
    else error(d, "qos durability: expected volatile or transient_local, got '" + s + "'");
  }
}

void FileReader::read_connections(const YAML::Node& list) {
  if (!list.IsSequence()) return error(list, "connections: expected a list");
  g_.connections.reserve(g_.connections.size() + list.size());
  input_wired_at_.reserve(g_.connections.size() + list.size());
  for (const auto& item : list) {
    ConnectionSpec c;
    c.where = at(item);
    if (item.IsScalar()) {
      const std::string text = item.Scalar();
      const auto arrow = text.find("->");
      if (arrow == std::string::npos) {
        error(item, "connection '" + text + "': expected 'NODE.PORT -> NODE.PORT'");
        continue;
      }
      auto trim = [](std::string s) {
        const auto b = s.find_first_not_of(" \t");
        const auto e = s.find_last_not_of(" \t");
        return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
      };
      c.from_where = c.to_where = c.where;
      if (!read_endpoint(item, trim(text.substr(0, arrow)), c.from) ||
          !read_endpoint(item, trim(text.substr(arrow + 2)), c.to)) {
        continue;
      }
    } else if (item.IsMap()) {
      check_keys(item, "connection", {"from", "to", "qos"});
      const auto from = item["from"];
      const auto to = item["to"];
      if (!from || !to) {
        error(item, "connection: expected both from: and to:");
        continue;
      }
      std::string f, t;
      if (!scalar_string(from, "connection from", f) || !scalar_string(to, "connection to", t)) continue;
      c.from_where = at(from);
      c.to_where = at(to);
      if (!read_endpoint(from, f, c.from) || !read_endpoint(to, t, c.to)) continue;
      if (const auto q = item["qos"]) read_qos(q, c.qos);
    } else {
      error(item, "connection: expected 'a.out -> b.in' or a mapping with from:, to:, qos:");
      continue;
    }
    // A connection to an input an included file wired replaces it (e.g. to give it QoS).
    auto& wiring = input_wired_at_[c.to.node + "." + c.to.port];
    const auto other_file = std::find_if(wiring.begin(), wiring.end(),
                                         [&](std::size_t i) { return g_.connections[i].where.file != file_; });
    if (other_file != wiring.end()) {
      g_.connections[*other_file] = std::move(c);
    } else {
      wiring.push_back(g_.connections.size());
      g_.connections.push_back(std::move(c));
    }
  }
}

}  // namespace

GraphSpec load_graph_file(const std::string& file, Diagnostics& diag) {
  GraphSpec g;
  g.file = file;
  g.name = fs::path(file).stem().string();
  FileReader reader(g, diag);
  std::vector<std::string> stack{fs::path(file).lexically_normal().string()};
  reader.read(file, {}, stack);
  detail::check_host_peers(g, diag);
  return g;
}

void apply_override(GraphSpec& graph, const std::string& assignment, Diagnostics& diag) {
  const SourceLocation where{"--set " + assignment, 0, 0};
  const auto eq = assignment.find('=');
  const auto dot = assignment.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot > eq || dot == 0 || dot + 1 == eq) {
    diag.error(where, "expected NODE.PARAM=VALUE (or SECTION.ENTRY=VALUE: robot., world., known.)");
    return;
  }
  const std::string node_name = assignment.substr(0, dot);
  std::string param = assignment.substr(dot + 1, eq - dot - 1);
  if (node_name == "robot" || node_name == "world" || node_name == "known") {
    const std::string entry = node_name + "." + param;
    if (!find_section_entry(entry)) {
      std::string known;
      for (const auto& e : section_entries()) known += (known.empty() ? "" : ", ") + std::string(e.name);
      diag.error(where, "unknown section entry '" + entry + "' (known: " + known + ")");
      return;
    }
    try {
      graph.sections[entry] = ParamEntry{YAML::Load(assignment.substr(eq + 1)), where};
    } catch (const YAML::Exception& e) {
      diag.error(where, "value is not valid YAML: " + e.msg);
    }
    return;
  }
  NodeSpec* node = graph.find_node(node_name);
  if (!node) {
    diag.error(where, "unknown node '" + node_name + "'");
    return;
  }
  auto* params = &node->params;
  if (const auto second = param.find('.'); second != std::string::npos) {
    const std::string law = param.substr(0, second);
    params = nullptr;
    for (auto& h : node->laws) {
      if (h.plugin == law) params = &h.params;
    }
    if (!params) {
      diag.error(where, "node '" + node_name + "' hosts no law '" + law + "'");
      return;
    }
    param = param.substr(second + 1);
  }
  try {
    (*params)[param] = ParamEntry{YAML::Load(assignment.substr(eq + 1)), where};
  } catch (const YAML::Exception& e) {
    diag.error(where, "value is not valid YAML: " + e.msg);
  }
}

}  // namespace selfmotion
