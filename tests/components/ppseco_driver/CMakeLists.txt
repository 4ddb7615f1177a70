# Tests of the ppseco_driver component. DDS domains 50-59, one per binary.
add_library(ppseco_driver_test_support STATIC fake_joints.cpp)
target_link_libraries(ppseco_driver_test_support PUBLIC selfmotion::ppseco)
target_compile_options(ppseco_driver_test_support PRIVATE ${SELFMOTION_WARNINGS})

add_subdirectory(fixtures)

# The plugin through the real loader, stepped in-process against FakeJoints (domain 50).
selfmotion_add_test(ppseco_driver_component_test
  SOURCES driver_component_test.cpp
  LIBRARIES selfmotion::testing ppseco_driver_test_support
  TIMEOUT 120)
add_dependencies(ppseco_driver_component_test selfmotion_ppseco_driver)

# Graphs run by `selfmotion run` against FakeJoints (domain 51).
selfmotion_add_test(ppseco_driver_graph_test
  SOURCES driver_graph_test.cpp
  LIBRARIES selfmotion::runtime ppseco_driver_test_support
  TIMEOUT 120)
target_include_directories(ppseco_driver_graph_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_dependencies(ppseco_driver_graph_test selfmotion_cli selfmotion_ppseco_driver selfmotion_ppseco_test_linear_torque)

# Closed loop through the bus with the arm simulator (domain 52).
if(TARGET selfmotion_arm_simulator)
  selfmotion_add_test(ppseco_driver_sim_test
    SOURCES driver_sim_test.cpp
    LIBRARIES selfmotion::runtime selfmotion::arm
    TIMEOUT 180)
  target_include_directories(ppseco_driver_sim_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  add_dependencies(ppseco_driver_sim_test selfmotion_cli selfmotion_ppseco_driver selfmotion_arm_simulator
    selfmotion_recorder selfmotion_ppseco_test_gravity_compensation)
endif()

# Its own binary: it replaces the global operator new to prove step() allocates nothing (domain 53).
selfmotion_add_test(ppseco_driver_realtime_test
  SOURCES driver_realtime_test.cpp
  LIBRARIES selfmotion::testing ppseco_driver_test_support
  TIMEOUT 60)
add_dependencies(ppseco_driver_realtime_test selfmotion_ppseco_driver)

# These drive the 1 kHz realtime loop: run them alone, not beside another test on a 2-core machine.
set_tests_properties(ppseco_driver_component_test ppseco_driver_graph_test PROPERTIES RUN_SERIAL TRUE)
