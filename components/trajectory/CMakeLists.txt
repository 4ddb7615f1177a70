# The math of the trajectory component (timing, Cartesian path, joint-path spline, holds) is a
# static library of its own, so its tests link it directly; the plugin adds the ports.
add_library(selfmotion_trajectory_core STATIC
  rest_to_rest.cpp cartesian_path.cpp joint_path_spline.cpp trajectory_generator.cpp task_check.cpp goal_plan.cpp)
target_include_directories(selfmotion_trajectory_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(selfmotion_trajectory_core PUBLIC Eigen3::Eigen selfmotion::arm)
target_compile_options(selfmotion_trajectory_core PRIVATE ${SELFMOTION_WARNINGS})
set_target_properties(selfmotion_trajectory_core PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

selfmotion_add_plugin(trajectory SOURCES trajectory.cpp LIBRARIES selfmotion_trajectory_core)
