# distance_monitor tests: the plugin in-process on DDS (domain 31) against brute force (FCL
# boxes and capsules, Minkowski enumeration for the arm plane), and the simulator end to end.
find_package(fcl REQUIRED)

selfmotion_add_test(distance_monitor_component_test
  SOURCES test_monitor_component.cpp ${PROJECT_SOURCE_DIR}/tests/support/malloc_counter.c
  LIBRARIES selfmotion::geometry selfmotion::testing octomap octomath fcl
  TIMEOUT 120)
target_include_directories(distance_monitor_component_test PRIVATE ${PROJECT_SOURCE_DIR}/tests
  ${PROJECT_SOURCE_DIR}/tests/framework/geometry)
add_dependencies(distance_monitor_component_test selfmotion_distance_monitor)

# The chain arm_simulator -> depth_sensor -> octomap_fusion -> distance_monitor through the CLI
# (domain 32), against the simulator's ground truth; only where the simulator is built.
if(TARGET selfmotion_arm_simulator AND TARGET selfmotion_depth_sensor AND TARGET selfmotion_cli)
  selfmotion_add_test(perception_simulator_test
    SOURCES test_simulator_end_to_end.cpp
    LIBRARIES selfmotion::testing selfmotion::scene
    TIMEOUT 120)
  target_include_directories(perception_simulator_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  add_dependencies(perception_simulator_test selfmotion_cli selfmotion_arm_simulator selfmotion_depth_sensor
    selfmotion_octomap_fusion selfmotion_distance_monitor)
endif()

# Its map thread and the step hand snapshots over in real time: run it alone.
set_tests_properties(distance_monitor_component_test PROPERTIES RUN_SERIAL TRUE)
