# Round trip of a 7-joint JointState between two processes: the framework against ddsperf.
add_executable(bench_roundtrip roundtrip_bench.cpp)
target_include_directories(bench_roundtrip PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(bench_roundtrip PRIVATE selfmotion::runtime)
target_compile_options(bench_roundtrip PRIVATE ${SELFMOTION_WARNINGS})
target_compile_definitions(bench_roundtrip PRIVATE
  SELFMOTION_SOURCE_DIR="${CMAKE_SOURCE_DIR}" SELFMOTION_BINARY_DIR="${CMAKE_BINARY_DIR}")
add_dependencies(bench_roundtrip selfmotion_cli)

# bench_graph_scale: loading and validating generated graphs of 1k-300k nodes (Google Benchmark).
if(SELFMOTION_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(bench_graph_scale graph_scale_bench.cpp)
  target_link_libraries(bench_graph_scale PRIVATE selfmotion::runtime benchmark::benchmark)
  target_compile_options(bench_graph_scale PRIVATE ${SELFMOTION_WARNINGS})
  add_dependencies(bench_graph_scale selfmotion_plugins)
endif()
