# fallback_planner: OMPL joint-space plans when self-motion cannot help. The planning (validity,
# goal family, timing) is a static library so that its tests and the benchmark run the plugin's
# own code; the plugin adds the ports. The map is read into voxels by the geometry library's
# OccupiedMap.
find_package(ompl REQUIRED)

add_library(selfmotion_fallback_planner_core STATIC arm_planner.cpp)
target_include_directories(selfmotion_fallback_planner_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(selfmotion_fallback_planner_core SYSTEM PUBLIC ${OMPL_INCLUDE_DIRS})
target_link_libraries(selfmotion_fallback_planner_core PUBLIC selfmotion::geometry selfmotion::arm ${OMPL_LIBRARIES})
target_compile_options(selfmotion_fallback_planner_core PRIVATE ${SELFMOTION_WARNINGS})
set_target_properties(selfmotion_fallback_planner_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

selfmotion_add_plugin(fallback_planner SOURCES fallback_planner.cpp
  LIBRARIES selfmotion_fallback_planner_core selfmotion::scene)
