# distance_monitor: the arm's distance to the map's obstacles every cycle. The map decoding is a
# static library so that the tests and the benchmarks run the plugin's own code.
find_package(octomap REQUIRED)

add_library(selfmotion_distance_monitor_core STATIC map_state.cpp)
target_include_directories(selfmotion_distance_monitor_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(selfmotion_distance_monitor_core PUBLIC selfmotion::geometry selfmotion::runtime octomap octomath)
target_compile_options(selfmotion_distance_monitor_core PRIVATE ${SELFMOTION_WARNINGS})

selfmotion_add_plugin(distance_monitor SOURCES distance_monitor.cpp
  LIBRARIES selfmotion_distance_monitor_core selfmotion::scene)
