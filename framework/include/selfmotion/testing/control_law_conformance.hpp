// The control-law conformance suite, for any law: the checks every built-in law passes, as
// GoogleTest cases. Target selfmotion::conformance (a static library: it counts the test
// thread's malloc and pthread_mutex_lock calls by standing in for them in the test binary),
// installed with the package when GoogleTest was found:
//
//   find_package(selfmotion REQUIRED)
//   add_executable(my_law_conformance my_law_conformance.cpp)
//   target_link_libraries(my_law_conformance PRIVATE selfmotion::conformance GTest::gtest_main)
//   add_dependencies(my_law_conformance my_law)          # the plugin under test
//
//   // my_law_conformance.cpp
//   #include "selfmotion/testing/control_law_conformance.hpp"
//   SELFMOTION_CONTROL_LAW_CONFORMANCE({.law = "my_law", .plugin_dirs = {MY_PLUGIN_DIR}});
//
// The law is loaded by name through the real plugin loader (PluginRegistry: the folders of
// $SELFMOTION_PLUGIN_PATH, <exe>/../lib/selfmotion/plugins, then plugin_dirs). For each law the
// suite `ControlLawConformance/<law>` has the cases
//   LoadsByNameWithAManifestOfItsKind   a control law's manifest, no ports, every parameter described
//   StartsBumplessAtRest                at rest on its reference, start() then update() = gravity (1 % of effort)
//   UpdateAllocatesNothingAndLocksNothing  200 updates: no malloc, no mutex lock on the calling thread
//   FiniteTorquesForRandomValidStates   300 random states within the joint limits: finite torques;
//                                       each declared diagnostic computed in some, no other written
//   RefusesOutOfRangeParametersByName   the graph validator refuses its first bounded number set
//                                       10x out of range, naming the law and the parameter
// and the suite `ConformanceCounters` checks the counters themselves see an allocation and a lock.
// The counters are the library's too, for checks of one's own (selfmotion/testing/
// malloc_counter.h, lock_counter.hpp: the calling thread's calls, between start and stop).
// The law is configured from its manifest's defaults for the arm of `urdf`.
#pragma once

#include <string>
#include <vector>

namespace selfmotion::testing {

struct ConformanceTarget {
  std::string law{};                       // the plugin name of the law
  std::vector<std::string> plugin_dirs{};  // searched after the loader's default folders
  // The arm the law is configured for; empty: hit_arm.urdf of the selfmotion linked with.
  std::string urdf{};
};

// Registers the suite for each target (before RUN_ALL_TESTS: from main, or at static
// initialisation through the macro below); every target needs its urdf. Returns true.
bool register_control_law_conformance(const std::vector<ConformanceTarget>& targets);

// The targets completed with what selfmotion::conformance knows (compile definitions of the
// target, in the build tree and in the installed package): the folder of selfmotion's own
// plugins appended to plugin_dirs (the suite validates a graph of the `controller` that hosts
// the law), and selfmotion's hit_arm.urdf where urdf is empty.
inline std::vector<ConformanceTarget> with_selfmotion_defaults(std::vector<ConformanceTarget> targets) {
  for (auto& t : targets) {
    (void)t;  // without the definitions (a build of its own), nothing to fill in
#ifdef SELFMOTION_CONFORMANCE_PLUGIN_DIR
    t.plugin_dirs.push_back(SELFMOTION_CONFORMANCE_PLUGIN_DIR);
#endif
#ifdef SELFMOTION_CONFORMANCE_CONFIGS_DIR
    if (t.urdf.empty()) t.urdf = std::string(SELFMOTION_CONFORMANCE_CONFIGS_DIR) + "/robots/hit_arm.urdf";
#endif
  }
  return targets;
}

}  // namespace selfmotion::testing

#define SELFMOTION_CONFORMANCE_CAT2(a, b) a##b
#define SELFMOTION_CONFORMANCE_CAT(a, b) SELFMOTION_CONFORMANCE_CAT2(a, b)
// At namespace scope, once per target list: SELFMOTION_CONTROL_LAW_CONFORMANCE({.law = "a"}, {.law = "b"});
#define SELFMOTION_CONTROL_LAW_CONFORMANCE(...)                                                  \
  [[maybe_unused]] static const bool SELFMOTION_CONFORMANCE_CAT(selfmotion_conformance_, __LINE__) = \
      ::selfmotion::testing::register_control_law_conformance(                                 \
          ::selfmotion::testing::with_selfmotion_defaults({__VA_ARGS__}))
