// A component plugin of this build driven in process by a unit test, with the test's own DDS
// endpoints (selfmotion::testing): what the perception components' tests share.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "selfmotion/runtime/plugin_loader.hpp"
#include "selfmotion/testing/test_context.hpp"

namespace selfmotion::testing {

// The plugins of this build.
inline const PluginRegistry& build_plugins() {
  static PluginRegistry r({std::string(SELFMOTION_BINARY_DIR) + "/lib/selfmotion/plugins"});
  return r;
}

// The plugin in process: inputs in `connected` read sm/src/<port>, outputs write sm/dut/<port>
// (but those in `unwired`), relative paths from the source tree; the test reads and writes the
// topics with its own endpoints. start() goes straight to configure(): the component's own
// checks of its parameters are under test, not the runtime's rule check.
struct SourceTreeDut : TestNode {
  SourceTreeDut(const std::string& plugin, const std::map<std::string, ParamValue>& set, dds::Participant& p,
                const std::vector<std::string>& connected, ClockMode clock = ClockMode::kRealtime,
                const std::vector<std::string>& unwired = {})
      : TestNode(build_plugins().find(plugin, PluginKind::kComponent), set, p, options(connected, clock, unwired)) {}
  static TestContextOptions options(const std::vector<std::string>& connected, ClockMode clock,
                                    const std::vector<std::string>& unwired) {
    TestContextOptions o;
    o.clock = clock;
    o.connected = connected;
    o.unwired = unwired;
    o.port_depth = 64;
    o.observe_outputs = false;
    o.base_dir = SELFMOTION_SOURCE_DIR;
    o.check_rules = false;
    return o;
  }
};

// The test's own reader or writer, 1000 samples deep.
template <class T>
struct DeepEndpoint : Endpoint<T> {
  DeepEndpoint(dds::Participant& p, const std::string& topic, bool writer) : Endpoint<T>(p, topic, writer, 1000) {}
};

}  // namespace selfmotion::testing
