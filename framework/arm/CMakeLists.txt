# The arm library: robot model from URDF, kinematics, dynamics, S-R-S structure and arm angle.
add_library(selfmotion_arm SHARED
  arm_angle.cpp
  data.cpp
  dynamics.cpp
  kinematics.cpp
  limits.cpp
  model.cpp
  reach.cpp
  srs.cpp
  urdf_loader.cpp)
add_library(selfmotion::arm ALIAS selfmotion_arm)
target_include_directories(selfmotion_arm PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/framework/include>)
target_link_libraries(selfmotion_arm PUBLIC Eigen3::Eigen PRIVATE PkgConfig::URDFDOM)
target_compile_options(selfmotion_arm PRIVATE ${SELFMOTION_WARNINGS})
