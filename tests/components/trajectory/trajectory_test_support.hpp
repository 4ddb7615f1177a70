// What the trajectory's tests share: the septic time scaling written out as its page gives it
// (docs/components/trajectory.md, "Timing": the oracle, never the plugin's own code), the plugin
// registry of the build, and one DDS participant per test binary.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>

#include "selfmotion/runtime/dds.hpp"
#include "selfmotion/runtime/plugin_loader.hpp"

namespace trajectory_test {

// s(u) = 35 u^4 - 84 u^5 + 70 u^6 - 20 u^7, held at 0 before and at 1 after the segment.
inline double septic(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return 35 * std::pow(u, 4) - 84 * std::pow(u, 5) + 70 * std::pow(u, 6) - 20 * std::pow(u, 7);
}

// The plugins the build made.
inline const selfmotion::PluginRegistry& registry() {
  static selfmotion::PluginRegistry r({std::string(SELFMOTION_BINARY_DIR) + "/lib/selfmotion/plugins"});
  return r;
}

// The test binary's participant on its own `domain` (each binary has one), loopback only.
template <int Domain>
selfmotion::dds::Participant& participant() {
  static selfmotion::dds::Participant p(Domain, selfmotion::dds::loopback_config_xml());
  return p;
}

}  // namespace trajectory_test
