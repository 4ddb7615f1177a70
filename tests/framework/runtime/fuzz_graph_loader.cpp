// libFuzzer target for the graph loader and validator. An input is up to three parts:
//
//   the graph document                 (written to graph.yaml)
//   #%inc.yaml                         (optional marker line; what follows is inc.yaml,
//   an included document                which the graph may name in include:)
//   #%set                              (optional marker line; each line after it is one
//   node.param=value                    --set override)
//
// The files go to a folder of this process under /tmp (the loader reads files only). Each input is
// loaded, overridden and validated against the plugins on the search path plus the fixture
// plugins; the graph's hosts and DOT are produced too. Property: no crash, hang, sanitizer report
// or exception, and every diagnostic has a place: FILE:LINE:COL (inside graph.yaml or inc.yaml:
// the line at most one past the last), or the --set override it came from.
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "selfmotion/runtime/graph.hpp"

namespace {

namespace fs = std::filesystem;
using namespace selfmotion;

constexpr std::string_view kIncMarker = "\n#%inc.yaml\n";
constexpr std::string_view kSetMarker = "\n#%set\n";
constexpr std::size_t kMaxOverrides = 8;

struct Workspace {
  fs::path dir;
  std::string graph, inc;
  std::unique_ptr<PluginRegistry> plugins;
};
Workspace* g_ws = nullptr;

void remove_workspace() {
  if (!g_ws) return;
  std::error_code ec;
  fs::remove_all(g_ws->dir, ec);
}

void write(const std::string& path, std::string_view text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  if (!out) {
    std::fprintf(stderr, "fuzz_graph_loader: cannot write %s\n", path.c_str());
    std::abort();
  }
}

int line_count(std::string_view text) { return static_cast<int>(std::count(text.begin(), text.end(), '\n')) + 1; }

[[noreturn]] void fail(const char* what, const Diagnostics& diag) {
  std::fprintf(stderr, "fuzz_graph_loader: %s\n%s", what, diag.str().c_str());
  std::abort();
}

void check_places(const Diagnostics& diag, std::string_view graph_text, std::string_view inc_text, bool has_inc) {
  for (const auto& d : diag.list()) {
    if (d.message.empty()) fail("a diagnostic without a message", diag);
    if (d.where.file.rfind("--set ", 0) == 0 && d.where.line == 0) continue;
    // A file outside the input (an absolute include) has no known length.
    int lines = d.where.line;
    if (d.where.file == g_ws->graph) lines = line_count(graph_text);
    else if (has_inc && d.where.file == g_ws->inc) lines = line_count(inc_text);
    if (d.where.file.empty() || d.where.line < 1 || d.where.line > lines + 1 || d.where.column < 1) {
      fail("a diagnostic without a FILE:LINE:COL place inside its file", diag);
    }
  }
}

void run_one(std::string_view text) {
  std::string_view graph_text = text, inc_text, set_text;
  bool has_inc = false;
  if (const auto s = graph_text.find(kSetMarker); s != std::string_view::npos) {
    set_text = graph_text.substr(s + kSetMarker.size());
    graph_text = graph_text.substr(0, s);
  }
  if (const auto i = graph_text.find(kIncMarker); i != std::string_view::npos) {
    inc_text = graph_text.substr(i + kIncMarker.size());
    graph_text = graph_text.substr(0, i);
    has_inc = true;
  }
  write(g_ws->graph, graph_text);
  if (has_inc) {
    write(g_ws->inc, inc_text);
  } else {
    std::error_code ec;
    fs::remove(g_ws->inc, ec);
  }

  Diagnostics diag;
  GraphSpec spec = load_graph_file(g_ws->graph, diag);
  std::size_t overrides = 0;
  while (!set_text.empty() && overrides < kMaxOverrides) {
    const auto nl = set_text.find('\n');
    const std::string line(set_text.substr(0, nl));
    set_text = nl == std::string_view::npos ? std::string_view() : set_text.substr(nl + 1);
    apply_override(spec, line, diag);
    ++overrides;
  }
  // The CLI validates only a spec that loaded cleanly; the validator must stand a partial one too.
  const ResolvedGraph resolved = validate_graph(spec, *g_ws->plugins, diag);
  for (const auto& h : spec.hosts) (void)host_network(spec, h.name);
  (void)host_network(spec, "");
  if (diag.empty()) (void)to_dot(spec, resolved);
  check_places(diag, graph_text, inc_text, has_inc);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_ws = new Workspace;
  g_ws->dir = (fs::temp_directory_path() / ("selfmotion_fuzz_graph." + std::to_string(::getpid()))).lexically_normal();
  fs::create_directories(g_ws->dir);
  g_ws->graph = (g_ws->dir / "graph.yaml").string();
  g_ws->inc = (g_ws->dir / "inc.yaml").string();
  g_ws->plugins = std::make_unique<PluginRegistry>(std::vector<fs::path>{FIXTURE_PLUGIN_DIR});
  std::atexit(remove_workspace);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    run_one(std::string_view(reinterpret_cast<const char*>(data), size));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_graph_loader: uncaught exception: %s\n", e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "fuzz_graph_loader: uncaught exception of unknown type\n");
    std::abort();
  }
  return 0;
}
