# The simulated arm on the PPSeCo bus (MuJoCo), and the model builder the depth sensor shares.

# Debian's MuJoCo config names /usr/include/libqhull_r/, which need not exist: keep only the
# include folders that do, and make the target visible to the depth sensor's folder too.
if(NOT TARGET mujoco::mujoco)
  find_package(mujoco 2.2 CONFIG REQUIRED)
  get_target_property(_mujoco_includes mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
  set(_existing)
  foreach(dir ${_mujoco_includes})
    if(EXISTS ${dir})
      list(APPEND _existing ${dir})
    endif()
  endforeach()
  set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_existing}" IMPORTED_GLOBAL TRUE)
endif()

# The MuJoCo world of robot + scene: shared by the arm simulator and the depth sensor, so the
# sensor sees what the simulator simulates.
add_library(selfmotion_sim_model STATIC robot_description.cpp sim_model.cpp)
target_include_directories(selfmotion_sim_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(selfmotion_sim_model
  PUBLIC mujoco::mujoco selfmotion::scene selfmotion::arm Eigen3::Eigen
  PRIVATE selfmotion::geometry)
target_compile_options(selfmotion_sim_model PRIVATE ${SELFMOTION_WARNINGS})

# Physics, joint side and bus without the component shell: what the tests and benchmarks drive.
add_library(selfmotion_arm_simulator_core STATIC
  arm_plant.cpp
  bus_simulator.cpp
  distance.cpp
  joint_side.cpp)
target_link_libraries(selfmotion_arm_simulator_core PUBLIC selfmotion_sim_model selfmotion::ppseco)
target_compile_options(selfmotion_arm_simulator_core PRIVATE ${SELFMOTION_WARNINGS})

selfmotion_add_plugin(arm_simulator SOURCES arm_simulator.cpp
  LIBRARIES selfmotion_arm_simulator_core)
