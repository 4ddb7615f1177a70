# The PPSeCo bus at 1 kHz against the arm simulator: ppseco_driver in the runtime against a bare
# loop of the same protocol work, in one invocation.
if(TARGET selfmotion_arm_simulator)
  add_executable(bench_bus bus_bench.cpp)
  target_include_directories(bench_bus PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(bench_bus PRIVATE selfmotion::ppseco)
  target_compile_options(bench_bus PRIVATE ${SELFMOTION_WARNINGS})
  target_compile_definitions(bench_bus PRIVATE
    SELFMOTION_SOURCE_DIR="${CMAKE_SOURCE_DIR}" SELFMOTION_BINARY_DIR="${CMAKE_BINARY_DIR}")
  add_dependencies(bench_bus selfmotion_cli selfmotion_ppseco_driver selfmotion_arm_simulator
    selfmotion_ppseco_test_gravity_compensation)
endif()
