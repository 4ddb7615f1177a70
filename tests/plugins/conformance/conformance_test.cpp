// The conformance suite of control-law plugins (selfmotion::conformance,
// framework/include/selfmotion/testing/control_law_conformance.hpp) on the built-in laws, loaded
// by name through the plugin loader from the build's plugin folder.
// SELFMOTION_CONFORMANCE_LAWS=a,b runs it on those laws instead, found through
// SELFMOTION_PLUGIN_PATH (tests/out_of_tree holds an installed law to it this way).
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "selfmotion/testing/control_law_conformance.hpp"

namespace {

using selfmotion::testing::ConformanceTarget;

// The built-in laws, or the comma-separated names in $SELFMOTION_CONFORMANCE_LAWS.
std::vector<ConformanceTarget> laws_under_test() {
  std::vector<std::string> names = {"nullspace_avoidance", "inverse_dynamics", "joint_trajectory", "gradient_projection"};
  if (const char* env = std::getenv("SELFMOTION_CONFORMANCE_LAWS"); env && *env) {
    names.clear();
    std::stringstream list(env);
    for (std::string name; std::getline(list, name, ',');) {
      if (!name.empty()) names.push_back(name);
    }
  }
  std::vector<ConformanceTarget> targets;
  for (const auto& n : names) targets.push_back({.law = n});
  return targets;
}

[[maybe_unused]] const bool registered = selfmotion::testing::register_control_law_conformance(
    selfmotion::testing::with_selfmotion_defaults(laws_under_test()));

}  // namespace
