// The subcommands of the `selfmotion` CLI. Each takes the arguments after its own name and
// returns the process exit code: 0 success, 1 runtime failure, 2 bad input (graph, arguments).
#pragma once

#include "selfmotion/runtime/graph.hpp"

namespace selfmotion::cli {

int run_command(int argc, char** argv);       // selfmotion run GRAPH ...
int validate_command(int argc, char** argv);  // selfmotion validate GRAPH ...
int plugins_command(int argc, char** argv);   // selfmotion plugins [--describe NAME]
int graph_command(int argc, char** argv);     // selfmotion graph GRAPH  (Graphviz DOT)
int echo_command(int argc, char** argv);      // selfmotion echo TOPIC   (JSON lines)
int robot_command(int argc, char** argv);     // selfmotion robot URDF ... (arm inspection)
int switch_command(int argc, char** argv);    // selfmotion switch NODE LAW
int request_command(int argc, char** argv);   // selfmotion request NODE VERB [ARG]
int experiment_command(int argc, char** argv);  // selfmotion experiment SPEC (runs, summary, plots)
int replay_command(int argc, char** argv);      // selfmotion replay DIR (the viewer over a recording)

// selfmotion run --view: adds a `viewer` node fed by the graph's producers (view_commands.cpp).
void add_viewer_node(GraphSpec& graph, Diagnostics& diag);

}  // namespace selfmotion::cli
