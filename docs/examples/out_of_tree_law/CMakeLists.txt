# An out-of-tree control law and component with their tests, built against an INSTALLED
# selfmotion (docs/PLUGINS.md):
#   cmake -S . -B build -G Ninja -DCMAKE_PREFIX_PATH=<selfmotion prefix>
#   cmake --build build && ctest --test-dir build
# Everything comes from find_package(selfmotion): the plugin helpers, selfmotion::testing (the
# TestContext the component's test drives it with) and selfmotion::conformance (the suite every
# built-in law passes). tests/out_of_tree/install_example_test runs exactly these lines.
cmake_minimum_required(VERSION 3.22)
project(posture_hold LANGUAGES CXX)

find_package(selfmotion 0.1 REQUIRED)
find_package(GTest REQUIRED)  # for the tests; selfmotion::conformance is defined because GoogleTest is found

selfmotion_add_control_law(posture_hold
  SOURCES posture_hold.cpp
  CLASS lab::PostureHold
  HEADER posture_hold.hpp)

selfmotion_add_component(speed_watch
  SOURCES speed_watch.cpp
  CLASS lab::SpeedWatch
  HEADER speed_watch.hpp)

enable_testing()
set(plugin_dir ${CMAKE_BINARY_DIR}/lib/selfmotion/plugins)

# The conformance suite on the law, loaded by name from this build's plugin folder.
add_executable(posture_hold_conformance test/posture_hold_conformance.cpp)
target_link_libraries(posture_hold_conformance PRIVATE selfmotion::conformance GTest::gtest_main)
target_compile_definitions(posture_hold_conformance PRIVATE PLUGIN_DIR="${plugin_dir}")
add_dependencies(posture_hold_conformance posture_hold)
add_test(NAME posture_hold_conformance COMMAND posture_hold_conformance)

# The component through the real loader, driven in process by selfmotion::testing::TestNode.
add_executable(speed_watch_test test/speed_watch_test.cpp)
target_link_libraries(speed_watch_test PRIVATE selfmotion::testing GTest::gtest_main)
target_compile_definitions(speed_watch_test PRIVATE PLUGIN_DIR="${plugin_dir}")
add_dependencies(speed_watch_test speed_watch)
add_test(NAME speed_watch_test COMMAND speed_watch_test)
