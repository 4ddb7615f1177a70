selfmotion_add_test(nullspace_avoidance_test SOURCES nullspace_avoidance_test.cpp LIBRARIES selfmotion::control)
target_include_directories(nullspace_avoidance_test PRIVATE ${PROJECT_SOURCE_DIR}/plugins/nullspace_avoidance)
add_dependencies(nullspace_avoidance_test selfmotion_plugins)

# Each stage of the law on its own (no plugin, no loader).
selfmotion_add_test(avoidance_stages_test SOURCES avoidance_stages_test.cpp LIBRARIES selfmotion::control TIMEOUT 60)
target_include_directories(avoidance_stages_test PRIVATE ${PROJECT_SOURCE_DIR}/plugins/nullspace_avoidance)
