# bench_perception: fusion throughput and distance-query latency, each against its baseline
# (plain OcTree::insertPointCloud, FCL's OcTree distance) in one run. Not a ctest test.
if(NOT SELFMOTION_BUILD_BENCHMARKS)
  return()
endif()
find_package(fcl REQUIRED)

add_executable(bench_perception bench_perception.cpp)
target_link_libraries(bench_perception PRIVATE selfmotion_octomap_fusion_core fcl)
target_compile_options(bench_perception PRIVATE ${SELFMOTION_WARNINGS})
target_compile_definitions(bench_perception PRIVATE SELFMOTION_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
