# bench_arm: the per-cycle arm computation against KDL (not a ctest test; run it by hand).
if(NOT SELFMOTION_BUILD_BENCHMARKS)
  return()
endif()
find_package(benchmark REQUIRED)
if(NOT TARGET PkgConfig::OROCOS_KDL)
  pkg_check_modules(OROCOS_KDL REQUIRED IMPORTED_TARGET GLOBAL orocos-kdl)
endif()

add_executable(bench_arm bench_arm.cpp)
# The KDL converter and the arm cases are the tests' own (tests/framework/arm).
target_link_libraries(bench_arm PRIVATE selfmotion::arm selfmotion_arm_kdl_oracle benchmark::benchmark)
target_compile_options(bench_arm PRIVATE ${SELFMOTION_WARNINGS})
target_compile_definitions(bench_arm PRIVATE SELFMOTION_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
