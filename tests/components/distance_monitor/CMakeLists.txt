# distance_monitor tests: the plugin in-process on DDS (domain 31) against brute force (FCL
# boxes and capsules, Minkowski enumeration for the arm plane), and the simulator end to end.
find_package(fcl REQUIRED)

selfmotion_add_test(distance_monitor_component_test
  SOURCES test_monitor_component.cpp ${PROJECT_SOURCE_DIR}/tests/framework/geometry/alloc_counter.c
  LIBRARIES selfmotion::geometry selfmotion::runtime octomap octomath fcl
  TIMEOUT 120)
target_include_directories(distance_monitor_component_test PRIVATE ${PROJECT_SOURCE_DIR}/tests
  ${PROJECT_SOURCE_DIR}/tests/framework/geometry)
add_dependencies(distance_monitor_component_test selfmotion_distance_monitor)
