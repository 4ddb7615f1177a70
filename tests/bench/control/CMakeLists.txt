# The controller's per-cycle cost: each control law's update, model included, against the 1 ms cycle.
add_executable(bench_control bench_control.cpp)
target_link_libraries(bench_control PRIVATE selfmotion::control)
target_compile_options(bench_control PRIVATE ${SELFMOTION_WARNINGS})
target_compile_definitions(bench_control PRIVATE
  SELFMOTION_SOURCE_DIR="${CMAKE_SOURCE_DIR}" SELFMOTION_BINARY_DIR="${CMAKE_BINARY_DIR}")
add_dependencies(bench_control selfmotion_plugins)
