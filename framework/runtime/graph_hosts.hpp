// The graph's hosts: section and top-level security: parsed into the DDS network settings
// (internal to the graph loader; the format is described in graph.hpp and docs/DISTRIBUTED.md).
#pragma once

#include <string>

#include "selfmotion/runtime/graph.hpp"

namespace selfmotion::detail {

// Fills host.network (from the defaults) from one host's settings mapping; every problem goes
// to `diag` with the place of the value. Relative file paths are resolved against `file`'s folder.
void parse_host_settings(HostSpec& host, const YAML::Node& settings, const std::string& file, Diagnostics& diag);

// The top-level security: mapping (documents shared by every host).
dds::SecurityConfig parse_security(const YAML::Node& node, const std::string& what, const std::string& file,
                                   Diagnostics& diag);

// After every file is read: each host's peers must be addresses or hosts of the graph.
void check_host_peers(const GraphSpec& graph, Diagnostics& diag);

}  // namespace selfmotion::detail
