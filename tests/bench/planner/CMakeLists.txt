# bench_planner: planning time in the in-plane scene, ours against a plain OMPL SimpleSetup with
# FCL 0.7's OcTree collision on the same map, in one run. Not a ctest test.
if(NOT SELFMOTION_BUILD_BENCHMARKS)
  return()
endif()
find_package(fcl REQUIRED)

add_executable(bench_planner bench_planner.cpp)
target_link_libraries(bench_planner PRIVATE selfmotion_fallback_planner_core selfmotion_octomap_fusion_core
  selfmotion::scene fcl)
target_compile_options(bench_planner PRIVATE ${SELFMOTION_WARNINGS})
target_compile_definitions(bench_planner PRIVATE SELFMOTION_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
