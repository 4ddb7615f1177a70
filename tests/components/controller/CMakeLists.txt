selfmotion_add_test(controller_stale_input_test SOURCES stale_input_test.cpp TIMEOUT 120)
target_include_directories(controller_stale_input_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_dependencies(controller_stale_input_test selfmotion_cli)

# Pre-flight refusals through the CLI on the paper's graph: exit 2, the message, no torque frame
# reaching the arm (domain 167, bus ports the kernel picks free).
selfmotion_add_test(preflight_run_test SOURCES preflight_run_test.cpp LIBRARIES selfmotion::arm TIMEOUT 600)
target_include_directories(preflight_run_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_dependencies(preflight_run_test selfmotion_cli selfmotion_controller selfmotion_trajectory selfmotion_arm_simulator
                 selfmotion_ppseco_driver selfmotion_distance_monitor selfmotion_depth_sensor selfmotion_octomap_fusion
                 selfmotion_task_monitor selfmotion_recorder)
