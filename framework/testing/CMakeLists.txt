# Test support for components and control laws, in the tree and out of it (installed with the
# package, docs/PLUGINS.md):
#   selfmotion_testing      TestContext / TestNode / Endpoint: a component driven in process
#                           (selfmotion/testing/test_context.hpp); needs no test framework
#   selfmotion_conformance  the control-law conformance suite as GoogleTest cases, and the
#                           malloc and lock counters it uses (control_law_conformance.hpp); only
#                           where GoogleTest is found. Static: the counters stand in for malloc
#                           and pthread_mutex_lock in the test binary itself.
add_library(selfmotion_testing SHARED test_context.cpp)
add_library(selfmotion::testing ALIAS selfmotion_testing)
target_include_directories(selfmotion_testing PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/framework/include>)
target_link_libraries(selfmotion_testing PUBLIC selfmotion::runtime)
# The framework's headers are C++20 (std::span, designated initializers): a test that links
# this gets the standard with it, in the tree and out of it.
target_compile_features(selfmotion_testing PUBLIC cxx_std_20)
target_compile_options(selfmotion_testing PRIVATE ${SELFMOTION_WARNINGS})

if(NOT TARGET GTest::gtest)
  find_package(GTest QUIET)
endif()
if(TARGET GTest::gtest)
  add_library(selfmotion_conformance STATIC control_law_conformance.cpp malloc_counter.c lock_counter.cpp)
  add_library(selfmotion::conformance ALIAS selfmotion_conformance)
  target_include_directories(selfmotion_conformance PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/framework/include>)
  target_link_libraries(selfmotion_conformance PUBLIC selfmotion::control selfmotion::arm GTest::gtest ${CMAKE_DL_LIBS})
  target_compile_features(selfmotion_conformance PUBLIC cxx_std_20)
  target_compile_options(selfmotion_conformance PRIVATE ${SELFMOTION_WARNINGS})
  # What with_selfmotion_defaults() fills in: selfmotion's own plugins (the `controller` the
  # suite validates a graph of) and its configs (hit_arm.urdf), in the build tree or installed.
  target_compile_definitions(selfmotion_conformance INTERFACE
    $<BUILD_INTERFACE:SELFMOTION_CONFORMANCE_PLUGIN_DIR="${SELFMOTION_PLUGIN_BUILD_DIR}">
    $<BUILD_INTERFACE:SELFMOTION_CONFORMANCE_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs">)
endif()
