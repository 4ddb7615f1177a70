// selfmotion run | validate | graph | plugins
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <thread>

#include "args.hpp"
#include "commands.hpp"
#include "outcome.hpp"
#include "plugin_markdown.hpp"
#include "selfmotion/runtime/graph.hpp"
#include "selfmotion/runtime/runtime.hpp"

namespace selfmotion::cli {

namespace {

constexpr const char* kRunUsage = R"(usage: selfmotion run GRAPH [options]

Runs the nodes of GRAPH (all of them, or those of one host) until Ctrl-C, --duration, or a node
asks to stop.

options:
  --host H                 run only the nodes whose host: is H (the rest run elsewhere)
  --set NODE.PARAM=VALUE   override a parameter (repeatable; VALUE is YAML)
  --duration S             stop after S seconds
  --summary FILE           write per-node statistics as JSON when done
  --log-level [NODE=]LEVEL trace, debug, info, warn, error, critical, off (repeatable)
  --domain N               DDS domain id (default: the graph's domain:, or $SELFMOTION_DOMAIN)
  --view                   add a viewer node: the page on http://127.0.0.1:8765/ (--set viewer.port=P)
)";

constexpr const char* kValidateUsage = R"(usage: selfmotion validate GRAPH [--set NODE.PARAM=VALUE]...

Checks GRAPH without running it: plugins, ports, types, wiring, parameters, hosts, QoS.
Prints every problem as FILE:LINE:COL: error: ... and exits 2 if there is one.
)";

constexpr const char* kGraphUsage = R"(usage: selfmotion graph GRAPH [--set NODE.PARAM=VALUE]... [--view]

Prints GRAPH as Graphviz DOT (nodes grouped by host), e.g.  selfmotion graph g.yaml | dot -Tpng > g.png
With --view, the graph as `selfmotion run GRAPH --view` would run it: the viewer node and its feeds.
)";

constexpr const char* kPluginsUsage = R"(usage: selfmotion plugins [--describe NAME [--markdown [--ports]]]

Lists the plugins on the search path ($SELFMOTION_PLUGIN_PATH, then the lib/selfmotion/plugins
folder beside the selfmotion binary), or prints one plugin's ports and parameters.

options:
  --describe NAME   one plugin's ports and parameters, from its manifest
  --markdown        with --describe: its parameter table in Markdown, as its page has it
                    (docs/components/update_tables.sh pastes it into the pages)
  --ports           with --markdown: its ports table instead
)";

std::atomic<bool> g_signalled{false};
extern "C" void on_signal(int) { g_signalled = true; }

struct LoadedGraph {
  GraphSpec spec;
  std::unique_ptr<PluginRegistry> plugins;
  ResolvedGraph resolved;
};

// Loads, overrides and validates; prints every diagnostic. False when there was one.
bool load(const std::string& file, const std::vector<std::string>& sets, LoadedGraph& out, bool view = false) {
  Diagnostics diag;
  out.spec = load_graph_file(file, diag);
  if (view && diag.empty()) add_viewer_node(out.spec, diag);
  for (const auto& s : sets) apply_override(out.spec, s, diag);
  out.plugins = std::make_unique<PluginRegistry>();
  if (diag.empty()) out.resolved = validate_graph(out.spec, *out.plugins, diag);
  if (!diag.empty()) {
    std::fputs(diag.str().c_str(), stderr);
    std::fprintf(stderr, "%zu error%s in %s\n", diag.list().size(), diag.list().size() == 1 ? "" : "s", file.c_str());
    return false;
  }
  return true;
}

nlohmann::json stats_json(const std::vector<NodeStats>& stats) {
  nlohmann::json nodes = nlohmann::json::array();
  for (const auto& s : stats) {
    nlohmann::json received = nlohmann::json::object(), sent = nlohmann::json::object();
    for (const auto& p : s.received) received[p.port] = p.count;
    for (const auto& p : s.sent) sent[p.port] = p.count;
    nodes.push_back({{"name", s.name}, {"plugin", s.plugin}, {"steps", s.steps},
                     {"deadline_misses", s.deadline_misses}, {"holds", s.holds},
                     {"step_time_max_s", s.step_time_max_s}, {"received", received}, {"sent", sent}});
  }
  return nodes;
}

}  // namespace

int run_command(int argc, char** argv) {
  Args args(argc, argv, {"--host", "--set", "--duration", "--summary", "--log-level", "--domain"}, {"--view"});
  if (args.help()) return std::fputs(kRunUsage, stdout), 0;
  if (!args.error().empty()) return usage_error("run", args.error(), kRunUsage);
  if (args.positional().size() != 1) return usage_error("run", "expected one GRAPH file", kRunUsage);

  RunOptions opts;
  opts.host = args.value("--host").value_or("");
  for (const auto& l : args.values("--log-level")) {
    const auto eq = l.find('=');
    const std::string level = eq == std::string::npos ? l : l.substr(eq + 1);
    if (spdlog::level::from_str(level) == spdlog::level::off && level != "off") {
      return usage_error("run", "--log-level: unknown level '" + level + "'", kRunUsage);
    }
    if (eq == std::string::npos) opts.default_log_level = level;
    else opts.log_levels[l.substr(0, eq)] = level;
  }
  std::optional<double> duration;
  std::string error;
  if (auto d = args.value("--duration")) {
    double seconds = 0;
    if (!parse_positive("--duration", *d, seconds, error)) return usage_error("run", error, kRunUsage);
    duration = seconds;
  }
  if (auto d = args.value("--domain")) {
    std::uint32_t domain = 0;
    if (!parse_domain("--domain", *d, domain, error)) return usage_error("run", error, kRunUsage);
    opts.domain = domain;
  } else if (std::optional<std::uint32_t> env; !env_domain(env, error)) {
    return usage_error("run", error, kRunUsage);
  }
  // Before the run, not after it: a summary that cannot be written is bad input.
  if (auto file = args.value("--summary")) {
    if (const std::string why = output_file_problem(*file); !why.empty()) {
      std::fprintf(stderr, "selfmotion run: --summary %s: %s\n", file->c_str(), why.c_str());
      return 2;
    }
  }
  spdlog::set_level(spdlog::level::from_str(opts.default_log_level));

  LoadedGraph g;
  if (!load(args.positional()[0], args.values("--set"), g, args.has("--view"))) return 2;

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::unique_ptr<Runtime> runtime;
  try {
    runtime = std::make_unique<Runtime>(g.resolved, opts);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "selfmotion run: %s\n", e.what());
    return 1;
  }
  if (runtime->node_count() == 0) {
    std::fprintf(stderr, "selfmotion run: no node of the graph runs on host '%s'\n", opts.host.c_str());
    return 2;
  }
  spdlog::info("graph '{}': {} node(s){}", g.spec.name, runtime->node_count(),
               opts.host.empty() ? "" : " on host '" + opts.host + "'");
  const auto t0 = std::chrono::steady_clock::now();
  if (Status s = runtime->start(); !s) {
    std::fprintf(stderr, "selfmotion run: %s\n", s.reason().c_str());
    return s.invalid() ? 2 : 1;
  }
  bool duration_reached = false;
  while (!g_signalled && !runtime->stop_requested()) {
    if (duration && std::chrono::steady_clock::now() - t0 >= std::chrono::duration<double>(*duration)) {
      duration_reached = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const auto stats = runtime->stats();
  runtime->stop();
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string fault = runtime->fault();
  const bool refused = runtime->fault_is_invalid_input();
  const auto reported = runtime->summary();
  runtime.reset();

  std::uint64_t misses = 0;
  for (const auto& s : stats) misses += s.deadline_misses;
  const Outcome outcome = decide_outcome({fault, refused, g_signalled, duration_reached}, reported);
  spdlog::info("stopped after {:.2f} s{}; outcome: {}; deadline misses: {}", elapsed, g_signalled ? " (signal)" : "",
               outcome_name(outcome), misses);
  if (auto file = args.value("--summary")) {
    nlohmann::json j = {{"graph", g.spec.name}, {"host", opts.host},          {"duration_s", elapsed},
                        {"outcome", outcome_name(outcome)}, {"fault", fault}, {"deadline_misses", misses},
                        {"nodes", stats_json(stats)}};
    for (const auto& [key, value] : reported) {
      std::visit([&](const auto& v) { j[key] = v; }, value);
    }
    std::ofstream f(*file);
    f << j.dump(2) << "\n";
    f.close();
    if (!f) {
      std::fprintf(stderr, "selfmotion run: --summary %s: writing failed\n", file->c_str());
      if (fault.empty()) return 1;
    }
  }
  if (!fault.empty()) {
    std::fprintf(stderr, "selfmotion run: %s\n", fault.c_str());
    return refused ? 2 : 1;
  }
  return 0;
}

int validate_command(int argc, char** argv) {
  Args args(argc, argv, {"--set"}, {});
  if (args.help()) return std::fputs(kValidateUsage, stdout), 0;
  if (!args.error().empty()) return usage_error("validate", args.error(), kValidateUsage);
  if (args.positional().size() != 1) return usage_error("validate", "expected one GRAPH file", kValidateUsage);
  LoadedGraph g;
  if (!load(args.positional()[0], args.values("--set"), g)) return 2;
  std::printf("%s: ok (%zu nodes, %zu connections)\n", args.positional()[0].c_str(), g.spec.nodes.size(),
              g.spec.connections.size());
  return 0;
}

int graph_command(int argc, char** argv) {
  Args args(argc, argv, {"--set"}, {"--view"});
  if (args.help()) return std::fputs(kGraphUsage, stdout), 0;
  if (!args.error().empty()) return usage_error("graph", args.error(), kGraphUsage);
  if (args.positional().size() != 1) return usage_error("graph", "expected one GRAPH file", kGraphUsage);
  LoadedGraph g;
  if (!load(args.positional()[0], args.values("--set"), g, args.has("--view"))) return 2;
  std::fputs(to_dot(g.spec, g.resolved).c_str(), stdout);
  return 0;
}

int plugins_command(int argc, char** argv) {
  Args args(argc, argv, {"--describe"}, {"--markdown", "--ports"});
  if (args.help()) return std::fputs(kPluginsUsage, stdout), 0;
  if (!args.error().empty()) return usage_error("plugins", args.error(), kPluginsUsage);
  if (!args.positional().empty()) {
    return usage_error("plugins", "unexpected argument '" + args.positional()[0] + "' (use --describe NAME)", kPluginsUsage);
  }
  if (args.has("--markdown") && !args.value("--describe")) {
    return usage_error("plugins", "--markdown needs --describe NAME", kPluginsUsage);
  }
  if (args.has("--ports") && !args.has("--markdown")) {
    return usage_error("plugins", "--ports needs --markdown", kPluginsUsage);
  }
  PluginRegistry registry;
  if (auto name = args.value("--describe")) {
    std::string error, other_error;
    auto lib = registry.find(*name, PluginKind::kComponent, error);
    if (!lib) lib = registry.find(*name, PluginKind::kControlLaw, other_error);
    if (!lib) {
      std::fprintf(stderr, "selfmotion plugins: %s\n", error.c_str());
      return 2;
    }
    const auto& m = lib->manifest();
    if (args.has("--markdown")) {
      std::fputs((args.has("--ports") ? ports_markdown(m) : parameters_markdown(m)).c_str(), stdout);
      return 0;
    }
    std::printf("%s (%s)\n  %s\n  library: %s\n", m.name.c_str(), to_string(m.kind), m.description.c_str(),
                lib->path().c_str());
    if (m.simulation) std::printf("  side: simulation (may read the graph's world:)\n");
    else if (m.observer) std::printf("  side: observer (judges or records a run; may read the ground truth)\n");
    else if (m.kind == PluginKind::kComponent) std::printf("  side: control (knows the world through its inputs and known:)\n");
    // PortSpec::required means something for inputs only.
    auto ports = [](const char* title, const std::vector<PortSpec>& list, bool inputs) {
      std::printf("%s:\n", title);
      if (list.empty()) std::printf("  (none)\n");
      for (const auto& p : list) {
        std::printf("  %-20s %-36s %s%s%s\n", p.name.c_str(), p.type->name, p.description.c_str(),
                    inputs && !p.required ? " (optional)" : "", p.ground_truth ? " (ground truth)" : "");
      }
    };
    if (m.kind == PluginKind::kComponent) {
      ports("inputs", m.inputs, true);
      ports("outputs", m.outputs, false);
    }
    std::printf("parameters:\n");
    if (m.params.empty()) std::printf("  (none)\n");
    for (const auto& p : m.params) {
      std::string range;
      if (p.type == ParamType::kInt || p.type == ParamType::kDouble || p.type == ParamType::kDoubleList) {
        if (std::isfinite(p.min) || std::isfinite(p.max)) range = " in [" + to_string(ParamValue(p.min)) + ", " + to_string(ParamValue(p.max)) + "]";
      }
      if (!p.choices.empty()) range = " one of " + to_string(ParamValue(p.choices));
      const std::string section = p.section.empty() ? "" : ", from the graph's " + p.section;
      std::printf("  %-20s %-15s %s%s%s%s\n      %s\n", p.name.c_str(), to_string(p.type),
                  p.default_value ? ("default " + default_text(*p.default_value)).c_str() : "REQUIRED",
                  p.unit.empty() ? "" : (" " + p.unit).c_str(), range.c_str(), section.c_str(), p.description.c_str());
    }
    if (m.kind == PluginKind::kControlLaw) {
      // What the controller's status carries of this law, by name (ControlOutput::diagnostics).
      std::printf("diagnostics:\n");
      if (m.diagnostics.empty()) std::printf("  (none)\n");
      for (const auto& d : m.diagnostics)
        std::printf("  %-20s %-15s %s\n", d.name.c_str(), d.unit.empty() ? "-" : d.unit.c_str(), d.description.c_str());
    }
    return 0;
  }
  std::printf("search path:\n");
  for (const auto& d : registry.search_path()) std::printf("  %s\n", d.c_str());
  std::printf("plugins:\n");
  for (const auto& lib : registry.libraries()) {
    const auto& m = lib->manifest();
    std::printf("  %-22s %-12s %s\n", m.name.c_str(), to_string(m.kind), m.description.c_str());
  }
  for (const auto& p : registry.problems()) std::printf("  problem: %s\n", p.c_str());
  return 0;
}

}  // namespace selfmotion::cli
