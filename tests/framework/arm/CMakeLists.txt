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

selfmotion_add_test(test_arm_reach
  SOURCES test_reach.cpp
  LIBRARIES selfmotion::arm selfmotion_arm_kdl_oracle
  TIMEOUT 120)

selfmotion_add_test(test_arm_no_allocation
  SOURCES test_no_allocation.cpp ${PROJECT_SOURCE_DIR}/tests/support/malloc_counter.c
  LIBRARIES selfmotion::arm selfmotion_arm_kdl_oracle
  TIMEOUT 60)

# Runs the built CLI, so only where the apps define it.
if(TARGET selfmotion_cli)
  find_package(nlohmann_json 3 REQUIRED)
  selfmotion_add_test(test_arm_robot_cli
    SOURCES test_robot_cli.cpp
    LIBRARIES selfmotion::arm selfmotion_arm_kdl_oracle nlohmann_json::nlohmann_json
    TIMEOUT 60)
  target_compile_definitions(test_arm_robot_cli PRIVATE SELFMOTION_CLI="$<TARGET_FILE:selfmotion_cli>")
  add_dependencies(test_arm_robot_cli selfmotion_cli)
endif()
