# Tests of the arm library against independent oracles: KDL (through the tests' own URDF
# converter), finite differences, and the paper's figures.
if(NOT TARGET PkgConfig::OROCOS_KDL)
  pkg_check_modules(OROCOS_KDL REQUIRED IMPORTED_TARGET GLOBAL orocos-kdl)
endif()

# The KDL oracle, shared with tests/bench/arm.
add_library(selfmotion_arm_kdl_oracle STATIC kdl_chain.cpp)
target_include_directories(selfmotion_arm_kdl_oracle PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(selfmotion_arm_kdl_oracle PUBLIC PkgConfig::OROCOS_KDL PRIVATE PkgConfig::URDFDOM)
target_compile_options(selfmotion_arm_kdl_oracle PRIVATE ${SELFMOTION_WARNINGS})

selfmotion_add_test(test_arm
  SOURCES test_model.cpp test_kdl_oracle.cpp test_arm_angle.cpp
  LIBRARIES selfmotion::arm selfmotion_arm_kdl_oracle
  TIMEOUT 120)

selfmotion_add_test(test_arm_no_allocation
  SOURCES test_no_allocation.cpp malloc_counter.c
  LIBRARIES selfmotion::arm selfmotion_arm_kdl_oracle
  TIMEOUT 60)

