// selfmotion run --view (a viewer node added to the graph) and selfmotion replay DIR (the viewer
// alone, over a recorder folder). The viewer itself is the `viewer` component plugin.
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <spdlog/spdlog.h>
#include <thread>

#include "args.hpp"
#include "commands.hpp"
#include "selfmotion/runtime/runtime.hpp"

namespace selfmotion::cli {

namespace {

constexpr const char* kReplayUsage = R"(usage: selfmotion replay DIR [options]

Serves the viewer's page over a recorded run (the recorder's CSV folder DIR), with play, pause
and a time slider, until Ctrl-C or --duration. Open http://ADDRESS:PORT/ in a browser.

options:
  --graph GRAPH     take the arm geometry, the scene and d_safe / d_lim from the graph that
                    made the recording (paths in it relative to it)
  --geometry FILE   arm capsules (configs/robots/NAME.geometry.yaml); overrides the graph's
  --scene FILE      scene with the true obstacles; overrides the graph's
  --address A       listen address (default 127.0.0.1)
  --port P          HTTP and WebSocket port (default 8765)
  --speed S         replay time per wall-clock time (default 1)
  --duration S      stop after S seconds
  --domain N        DDS domain id (default: $SELFMOTION_DOMAIN, else 0)
)";

std::atomic<bool> g_replay_signalled{false};
extern "C" void on_replay_signal(int) { g_replay_signalled = true; }

// Where the viewer's inputs come from: the first node of the graph with an output of that type.
struct Feed {
  const char* input;
  const MessageType& type;
  int depth;  // every distance report counts for the closest approach
};

void copy_param(const GraphSpec& graph, const std::string& name, NodeSpec& viewer) {
  for (const NodeSpec& n : graph.nodes) {
    auto it = n.params.find(name);
    if (it == n.params.end() || !it->second.value.IsScalar() || it->second.value.Scalar() == "none") continue;
    viewer.params[name] = it->second;
    return;
  }
}

void copy_law_param(const GraphSpec& graph, const std::string& name, NodeSpec& viewer) {
  for (const NodeSpec& n : graph.nodes) {
    for (const HostedSpec& h : n.laws) {
      if (auto it = h.params.find(name); it != h.params.end()) {
        viewer.params[name] = it->second;
        return;
      }
    }
  }
}

NodeSpec viewer_node(const GraphSpec& graph, const std::string& where) {
  NodeSpec v;
  v.name = "viewer";
  v.plugin = "viewer";
  v.rate_hz = 30;
  v.where = v.plugin_where = v.rate_where = SourceLocation{where, 0, 0};
  copy_param(graph, "geometry", v);
  copy_param(graph, "scene", v);
  copy_law_param(graph, "d_safe", v);
  copy_law_param(graph, "d_lim", v);
  return v;
}

}  // namespace

void add_viewer_node(GraphSpec& graph, Diagnostics& diag) {
  const SourceLocation where{"--view", 0, 0};
  if (graph.find_node("viewer")) {
    diag.error(where, "the graph already has a node 'viewer'");
    return;
  }
  NodeSpec viewer = viewer_node(graph, "--view");
  const Feed feeds[] = {{"joint_state", MessageTraits<msg::JointState>::type(), 1},
                        {"map", MessageTraits<msg::MapUpdate>::type(), 64},
                        {"distance", MessageTraits<msg::DistanceReport>::type(), 2000},
                        {"status", MessageTraits<msg::ControllerStatus>::type(), 1},
                        {"reference", MessageTraits<msg::CartesianReference>::type(), 1}};
  PluginRegistry plugins;
  const auto is_truth = [](const std::string& port) { return port.size() >= 6 && port.ends_with("_truth"); };
  for (const Feed& f : feeds) {
    // The first output of the feed's type, a simulator's ground truth (a port NAME_truth) only
    // when nothing else has one: the view shows what the system itself knows.
    std::optional<ConnectionSpec> chosen;
    bool chosen_is_truth = false;
    for (const NodeSpec& n : graph.nodes) {
      std::string error;
      const auto lib = plugins.find(n.plugin, PluginKind::kComponent, error);
      if (!lib) continue;
      for (const PortSpec& out : lib->manifest().outputs) {
        if (std::string(out.type->name) != f.type.name) continue;
        if (chosen && (is_truth(out.name) || !chosen_is_truth)) continue;
        ConnectionSpec c;
        c.from = {n.name, out.name};
        c.to = {"viewer", f.input};
        c.qos.qos.depth = f.depth;
        c.where = c.from_where = c.to_where = c.qos.where = where;
        chosen = c;
        chosen_is_truth = is_truth(out.name);
      }
    }
    if (chosen) graph.connections.push_back(*chosen);
  }
  graph.nodes.push_back(std::move(viewer));
}

int replay_command(int argc, char** argv) {
  Args args(argc, argv, {"--graph", "--geometry", "--scene", "--address", "--port", "--speed", "--duration", "--domain"}, {});
  if (args.help()) return std::fputs(kReplayUsage, stdout), 0;
  if (!args.error().empty()) return usage_error("replay", args.error(), kReplayUsage);
  if (args.positional().size() != 1) return usage_error("replay", "expected one recorder folder DIR", kReplayUsage);
  const auto absolute = [](const std::string& p) { return std::filesystem::absolute(p).lexically_normal().string(); };
  {
    std::error_code ec;
    const std::string& dir = args.positional()[0];
    if (!std::filesystem::exists(dir, ec)) return usage_error("replay", dir + ": no such folder", kReplayUsage);
    if (!std::filesystem::is_directory(dir, ec)) return usage_error("replay", dir + ": not a folder", kReplayUsage);
  }
  std::optional<double> duration;
  RunOptions opts;
  std::string error;
  if (auto d = args.value("--duration")) {
    double seconds = 0;
    if (!parse_positive("--duration", *d, seconds, error)) return usage_error("replay", error, kReplayUsage);
    duration = seconds;
  }
  if (auto d = args.value("--speed")) {
    double speed = 0;
    if (!parse_positive("--speed", *d, speed, error)) return usage_error("replay", error, kReplayUsage);
  }
  if (auto d = args.value("--domain")) {
    std::uint32_t domain = 0;
    if (!parse_domain("--domain", *d, domain, error)) return usage_error("replay", error, kReplayUsage);
    opts.domain = domain;
  } else if (std::optional<std::uint32_t> env; !env_domain(env, error)) {
    return usage_error("replay", error, kReplayUsage);
  }

  Diagnostics diag;
  GraphSpec source;
  if (auto g = args.value("--graph")) source = load_graph_file(*g, diag);
  GraphSpec spec;
  spec.name = source.name.empty() ? "replay" : source.name;
  spec.file = args.value("--graph") ? absolute(*args.value("--graph")) : absolute("replay");
  NodeSpec viewer = viewer_node(source, "selfmotion replay");
  const auto set = [&](const char* param, const std::string& yaml) {
    const SourceLocation where{std::string("selfmotion replay ") + param, 0, 0};
    try {
      viewer.params[param] = ParamEntry{YAML::Load(yaml), where};
    } catch (const YAML::Exception& e) {
      diag.error(where, "'" + yaml + "' is not valid YAML: " + e.msg);
    }
  };
  const auto quoted = [](const std::string& s) { return "'" + s + "'"; };
  set("replay_dir", quoted(absolute(args.positional()[0])));
  if (auto v = args.value("--geometry")) set("geometry", quoted(absolute(*v)));
  if (auto v = args.value("--scene")) set("scene", quoted(absolute(*v)));
  if (auto v = args.value("--address")) set("address", quoted(*v));
  if (auto v = args.value("--port")) set("port", *v);
  if (auto v = args.value("--speed")) set("replay_speed", *v);
  spec.nodes.push_back(std::move(viewer));

  PluginRegistry plugins;
  ResolvedGraph resolved;
  if (diag.empty()) resolved = validate_graph(spec, plugins, diag);
  if (!diag.empty()) {
    std::fputs(diag.str().c_str(), stderr);
    return 2;
  }
  std::signal(SIGINT, on_replay_signal);
  std::signal(SIGTERM, on_replay_signal);
  try {
    Runtime runtime(resolved, opts);
    if (Status s = runtime.start(); !s) {
      std::fprintf(stderr, "selfmotion replay: %s\n", s.reason().c_str());
      return s.invalid() ? 2 : 1;
    }
    const auto t0 = std::chrono::steady_clock::now();
    while (!g_replay_signalled && !runtime.stop_requested()) {
      if (duration && std::chrono::steady_clock::now() - t0 >= std::chrono::duration<double>(*duration)) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    runtime.stop();
    if (!runtime.fault().empty()) {
      std::fprintf(stderr, "selfmotion replay: %s\n", runtime.fault().c_str());
      return 1;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "selfmotion replay: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace selfmotion::cli
