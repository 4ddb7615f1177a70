# The simulated arm on the PPSeCo bus (MuJoCo). Its world (robot + scene -> one MuJoCo model) is
# the framework's selfmotion::sim, which the depth sensor builds too.

# Physics, joint side and bus without the component shell: what the tests and benchmarks drive.
add_library(selfmotion_arm_simulator_core STATIC
  arm_plant.cpp
  bus_simulator.cpp
  distance.cpp
  joint_side.cpp)
target_include_directories(selfmotion_arm_simulator_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(selfmotion_arm_simulator_core PUBLIC selfmotion::sim selfmotion::ppseco)
target_compile_options(selfmotion_arm_simulator_core PRIVATE ${SELFMOTION_WARNINGS})

selfmotion_add_plugin(arm_simulator SOURCES arm_simulator.cpp
  LIBRARIES selfmotion_arm_simulator_core)
