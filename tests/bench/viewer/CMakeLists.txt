# The controller's timing with the viewer attached and without, in one invocation (bench_viewer).
# timed_controller (the controller, each step timed) lives in a test plugin folder of its own.
if(TARGET selfmotion_viewer AND TARGET selfmotion_controller)
  set(_plugins ${CMAKE_BINARY_DIR}/lib/selfmotion/test_plugins/bench_viewer)
  selfmotion_add_plugin(bench_timed_controller SOURCES timed_controller.cpp)
  set_target_properties(selfmotion_bench_timed_controller PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${_plugins})
  target_compile_definitions(selfmotion_bench_timed_controller PRIVATE
    SELFMOTION_CONTROLLER_PLUGIN="$<TARGET_FILE:selfmotion_controller>")

  add_executable(bench_viewer bench_viewer.cpp)
  target_include_directories(bench_viewer PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(bench_viewer PRIVATE civetweb::civetweb)
  target_compile_options(bench_viewer PRIVATE ${SELFMOTION_WARNINGS})
  target_compile_definitions(bench_viewer PRIVATE SELFMOTION_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SELFMOTION_BINARY_DIR="${CMAKE_BINARY_DIR}" BENCH_PLUGIN_DIR="${_plugins}")
  add_dependencies(bench_viewer selfmotion_cli selfmotion_viewer selfmotion_bench_timed_controller)
endif()
