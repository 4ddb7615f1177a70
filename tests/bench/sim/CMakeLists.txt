# bench_sim: the arm simulator's step against a bare mj_step of the same model (not a ctest
# test; run it by hand: build/bin/bench_sim [steps]).
if(NOT SELFMOTION_BUILD_BENCHMARKS)
  return()
endif()
add_executable(bench_sim bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE selfmotion_arm_simulator_core selfmotion_depth_camera selfmotion::arm)
target_compile_options(bench_sim PRIVATE ${SELFMOTION_WARNINGS})
target_compile_definitions(bench_sim PRIVATE SELFMOTION_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
