// selfmotion: the command-line entry point. Each subcommand lives in its own function
// (commands.hpp); this file only dispatches.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "commands.hpp"

namespace {

constexpr const char* kUsage = R"(selfmotion - a dataflow runtime for redundant-arm control

usage: selfmotion COMMAND [ARGS...]

commands:
  run GRAPH [--host H] [--set NODE.PARAM=V]... [--duration S] [--summary FILE]
            [--log-level [NODE=]LEVEL]... [--domain N] [--view]
                         run a graph (all nodes, or those of host H)
  validate GRAPH [--set ...]   check a graph without running it
  graph GRAPH [--view]         print the graph as Graphviz DOT
  plugins [--describe NAME [--markdown [--ports]]]
                               list plugins, or print one's ports and parameters
                               (--markdown: its page's parameter table)
  echo TOPIC [--count N] [--timeout S] [--domain N]
                               print a topic's samples as JSON lines
  experiment SPEC [--out DIR]  run an experiment's runs, check them, plot them
  replay DIR [--graph GRAPH]   the viewer's page over a recorded run (play, pause, slider)
  switch NODE LAW              switch a running controller's law (bumpless)
  request NODE VERB [ARG]      send a request to a node of a running graph
  robot URDF [--tip FRAME] [--q Q1,...,Q7] [--json]
                               inspect a robot description

Every command takes --help; options are --opt VALUE or --opt=VALUE.
Exit codes: 0 ok, 1 runtime failure, 2 bad input.
)";

int dispatch(const std::string& command, int argc, char** argv) {
  using namespace selfmotion::cli;
  if (command == "run") return run_command(argc - 1, argv + 1);
  if (command == "validate") return validate_command(argc - 1, argv + 1);
  if (command == "graph") return graph_command(argc - 1, argv + 1);
  if (command == "plugins") return plugins_command(argc - 1, argv + 1);
  if (command == "echo") return echo_command(argc - 1, argv + 1);
  if (command == "robot") return robot_command(argc - 1, argv + 1);
  if (command == "switch") return switch_command(argc - 1, argv + 1);
  if (command == "request") return request_command(argc - 1, argv + 1);
  if (command == "experiment") return experiment_command(argc - 1, argv + 1);
  if (command == "replay") return replay_command(argc - 1, argv + 1);
  std::fprintf(stderr, "selfmotion: unknown command '%s'\n\n%s", command.c_str(), kUsage);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "help")) {
    std::fputs(kUsage, argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  const std::string command = argv[1];
  // The last resort: every command reports its own failures with an exit code; an exception
  // that still escapes one is a bug, but it ends as a message and exit 1, never as
  // "terminate called" and an abort.
  try {
    return dispatch(command, argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "selfmotion %s: internal error: %s\n", command.c_str(), e.what());
  } catch (...) {
    std::fprintf(stderr, "selfmotion %s: internal error: an unknown exception\n", command.c_str());
  }
  return 1;
}
