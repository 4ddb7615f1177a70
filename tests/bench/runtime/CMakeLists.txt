# Round trip of a 7-joint JointState between two processes: the framework against ddsperf.
add_executable(bench_roundtrip roundtrip_bench.cpp)
target_include_directories(bench_roundtrip PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(bench_roundtrip PRIVATE selfmotion::runtime)
target_compile_options(bench_roundtrip PRIVATE ${SELFMOTION_WARNINGS})
target_compile_definitions(bench_roundtrip PRIVATE
  SELFMOTION_SOURCE_DIR="${CMAKE_SOURCE_DIR}" SELFMOTION_BINARY_DIR="${CMAKE_BINARY_DIR}")
add_dependencies(bench_roundtrip selfmotion_cli)
