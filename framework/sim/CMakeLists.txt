# selfmotion_sim: the MuJoCo world of the simulation stand-ins (robot URDF + scene -> one model,
# docs/components/arm_simulator.md), shared by the arm simulator and the depth sensor so that the sensor sees
# exactly what the simulator simulates.
include(${PROJECT_SOURCE_DIR}/framework/cmake/SelfmotionMujoco.cmake)
selfmotion_find_mujoco(REQUIRED)

add_library(selfmotion_sim SHARED
  robot_description.cpp
  sim_model.cpp)
add_library(selfmotion::sim ALIAS selfmotion_sim)
target_include_directories(selfmotion_sim PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/framework/include>)
target_link_libraries(selfmotion_sim
  PUBLIC mujoco::mujoco selfmotion::scene selfmotion::arm Eigen3::Eigen
  PRIVATE selfmotion::geometry)
target_compile_options(selfmotion_sim PRIVATE ${SELFMOTION_WARNINGS})
