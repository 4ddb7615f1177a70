# Tests of the ppseco_driver component against a fake joint side (FakeJoints) on 127.0.0.1.
# DDS domains 50-59 (one per binary).
add_library(ppseco_driver_test_support STATIC fake_joints.cpp)
target_link_libraries(ppseco_driver_test_support PUBLIC selfmotion::ppseco)
target_compile_options(ppseco_driver_test_support PRIVATE ${SELFMOTION_WARNINGS})

# The plugin through the real loader, stepped in-process (domain 50).
selfmotion_add_test(ppseco_driver_component_test
  SOURCES driver_component_test.cpp
  LIBRARIES selfmotion::runtime ppseco_driver_test_support
  TIMEOUT 120)
add_dependencies(ppseco_driver_component_test selfmotion_ppseco_driver)
