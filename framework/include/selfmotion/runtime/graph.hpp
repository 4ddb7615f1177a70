// The graph file: loading (with includes and overrides) and validation.
//
//   graph: name                      # optional, default: the file's stem
//   include: [base.yaml, ...]        # loaded first; this file's entries override theirs
//   clock: realtime | lockstep
//   domain: 0                        # DDS domain id
//   hosts: {arm: {}, perception: {}} # optional; default one host "local"
//     NAME: {address: 198.51.100.1, interface: eth0, peers: [HOST | ADDRESS, ...],
//            multicast: false, domain: N, partitions: [p, ...], lease_ms: 500,
//            max_participants: 40, security: {certificate: F, private_key: F, ...}}
//     (docs/DISTRIBUTED.md; without address, interface and peers: the loopback-only default)
//   security: {identity_ca: F, permissions_ca: F, governance: F, permissions: F}  # every host's
//   robot: {urdf: F, geometry: F, q0_deg: [..]}  # the arm, shared by every node that needs it
//   world: {scene: F}                # the simulated world: read by simulation nodes only
//   known: {fixtures: F}             # fixtures the deployment declares (a file of its own)
//     A node parameter bound to a section entry (ParamSpec::section) takes it unless the node
//     sets the parameter itself. A control-side node (its manifest not marked simulation) that
//     reads the world: file, through a section or a parameter naming the same file, is refused:
//     the truth firewall (docs/ARCHITECTURE.md). robot, world and known are not node names.
//   nodes:
//     NAME: {plugin: P, host: H, rate: HZ | trigger: [inputs], timeout_ms: T,
//            dispatch: thread | inline,
//            log_level: info, realtime: {priority: 80, cpu: 1}, params: {...},
//            laws: {LAW: {params...}, ...}}     # control laws a controller node hosts
//   connections:
//     - a.out -> b.in
//     - {from: a.out, to: b.in, qos: {reliability: reliable | best_effort, depth: 1,
//                                      deadline_ms: 5, liveliness_ms: 100}}
//
// Every problem is collected as a Diagnostic with FILE:LINE:COL before anything starts.
#pragma once

#include <yaml-cpp/yaml.h>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "selfmotion/runtime/component.hpp"
#include "selfmotion/runtime/dds.hpp"
#include "selfmotion/runtime/parameters.hpp"
#include "selfmotion/runtime/plugin_loader.hpp"

namespace selfmotion {

struct SourceLocation {
  std::string file;
  int line = 0;    // 1-based
  int column = 0;  // 1-based
  std::string str() const;
};

struct Diagnostic {
  SourceLocation where;
  std::string message;
  std::string str() const { return where.str() + ": error: " + message; }
};

class Diagnostics {
 public:
  void error(const SourceLocation& where, std::string message);
  bool empty() const { return list_.empty(); }
  const std::vector<Diagnostic>& list() const { return list_; }
  std::string str() const;  // one line per diagnostic

 private:
  std::vector<Diagnostic> list_;
};

enum class Dispatch { kThread, kInline };

struct ParamEntry {
  YAML::Node value;
  SourceLocation where;
};

struct RealtimeSpec {
  std::optional<int> priority;  // SCHED_FIFO priority 1..99
  std::optional<int> cpu;       // pin to this CPU
};

// A plugin hosted by a node (a control law of a controller), with its own parameters.
struct HostedSpec {
  std::string plugin;
  std::map<std::string, ParamEntry> params;
  SourceLocation where;
};

struct NodeSpec {
  std::string name;
  std::string plugin;
  std::string host;  // empty: the first host
  double rate_hz = 0;
  std::vector<std::string> trigger;
  double timeout_s = 0;  // triggered nodes (dispatch: thread): step with timed_out after this
  Dispatch dispatch = Dispatch::kThread;
  std::string log_level;
  RealtimeSpec realtime;
  std::map<std::string, ParamEntry> params;
  std::vector<HostedSpec> laws;  // `laws:` section: control laws this node may run
  SourceLocation where, plugin_where, host_where, rate_where, trigger_where, timeout_where;
};

struct QosSpec {
  dds::Qos qos;
  SourceLocation where;
};

struct Endpoint {
  std::string node;
  std::string port;
};

struct ConnectionSpec {
  Endpoint from, to;
  QosSpec qos;
  SourceLocation where, from_where, to_where;
};

struct HostSpec {
  std::string name;
  YAML::Node settings;  // network settings as written
  SourceLocation where;
  // Parsed from `settings` (graph_hosts.cpp). `peers` may name other hosts: host_network()
  // resolves them to their addresses.
  dds::NetworkConfig network;
  bool networked = false;           // address, interface or peers given: not the loopback default
  bool peers_given = false;
  std::vector<SourceLocation> peer_where;  // one per network.peers entry
  std::optional<int> domain;        // overrides the graph's domain for this host's process
};

struct GraphSpec {
  std::string name;
  std::string file;
  ClockMode clock = ClockMode::kRealtime;
  int domain = 0;
  bool lock_memory = false;
  std::vector<HostSpec> hosts;
  std::optional<dds::SecurityConfig> security;  // top-level security: defaults of every host
  std::vector<NodeSpec> nodes;
  std::vector<ConnectionSpec> connections;
  // The robot:, world: and known: sections, by entry ("robot.urdf"); a later file or an
  // override (--set world.scene=F) replaces an entry.
  std::map<std::string, ParamEntry> sections;

  // Hash lookup (an index kept beside `nodes`, rebuilt when nodes were added or removed).
  const NodeSpec* find_node(const std::string& name) const;
  NodeSpec* find_node(const std::string& name);
  const HostSpec* find_host(const std::string& name) const;
  const std::string& host_of(const NodeSpec& node) const;

 private:
  mutable std::unordered_map<std::string, std::size_t> node_index_;
};

// Reads `file` and its includes. Syntax and structure errors go to `diag`; the returned spec
// holds whatever could be read.
GraphSpec load_graph_file(const std::string& file, Diagnostics& diag);

// The Cyclone settings of `host`'s process: its network settings with host names among the
// peers resolved to addresses; without peers, every networked host's address (its own too, for
// a second process on the same machine). The top-level security: fills what the host's own
// security: leaves out. An empty or unknown host gives the loopback-only default.
dds::NetworkConfig host_network(const GraphSpec& graph, const std::string& host);

// Applies one "node.param=value", "node.law.param=value" or "section.entry=value" (robot., world.,
// known.) override (value parsed as YAML).
void apply_override(GraphSpec& graph, const std::string& assignment, Diagnostics& diag);

// A node whose plugin and parameters passed validation.
struct ResolvedPlugin {
  std::string name;
  std::shared_ptr<PluginLibrary> library;
  Parameters params;
};

struct ResolvedNode {
  const NodeSpec* spec = nullptr;
  std::shared_ptr<PluginLibrary> library;
  Parameters params;
  std::vector<ResolvedPlugin> laws;  // in the order of the node's laws: section
};

struct ResolvedGraph {
  const GraphSpec* spec = nullptr;
  std::vector<ResolvedNode> nodes;  // in file order
  // Hash lookup; validate_graph fills the index, a graph built by hand gets a linear search.
  const ResolvedNode* find(const std::string& name) const;
  std::unordered_map<std::string, std::size_t> index;  // node name -> position in nodes
};

// A path parameter made usable, as Context::resolve_path gives it to a node: absolute paths
// stay, relative ones are taken from the folder of the graph's file.
std::string resolve_graph_path(const GraphSpec& graph, const std::string& path);

// The parameters a node (or one of its laws) is given: its own, plus the section entries its
// manifest binds (ParamSpec::section) that it does not set, each with its place in the graph.
std::map<std::string, ParamEntry> effective_params(const GraphSpec& graph, const std::map<std::string, ParamEntry>& own,
                                                   const PluginManifest& manifest);

// The rules of the node's manifest and of its hosted laws' manifests (ManifestBuilder::rule_*,
// files they name opened and parsed), each violation at the place of its parameter in the graph
// (the node's place for a default). validate_graph calls it for every node; the runtime calls it
// again before configure(), so `validate` and `run` refuse the same parameters.
void check_node_rules(const GraphSpec& graph, const ResolvedNode& node, Diagnostics& diag);

// Checks plugins, ports, types, wiring, parameters and their rules, hosts and QoS; every
// problem goes to `diag`.
ResolvedGraph validate_graph(const GraphSpec& graph, const PluginRegistry& plugins, Diagnostics& diag);

// Graphviz DOT of the graph (nodes clustered by host, edges labelled with message types).
std::string to_dot(const GraphSpec& graph, const ResolvedGraph& resolved);

}  // namespace selfmotion
