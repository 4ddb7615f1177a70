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

# bench_perception_realtime: two 30 Hz cameras, fusion and the monitor beside the 1 kHz torque loop
# on the real-time clock, runs with perception alternating with runs without (realtime.yaml).
add_executable(bench_perception_realtime bench_perception_realtime.cpp)
target_include_directories(bench_perception_realtime PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_options(bench_perception_realtime PRIVATE ${SELFMOTION_WARNINGS})
target_compile_definitions(bench_perception_realtime PRIVATE SELFMOTION_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SELFMOTION_BINARY_DIR="${CMAKE_BINARY_DIR}")
add_dependencies(bench_perception_realtime selfmotion_cli selfmotion_plugins)
