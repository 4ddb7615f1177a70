# The planning library against brute force and the OMPL planners by name (no DDS).
selfmotion_add_test(fallback_planner_test SOURCES planner_test.cpp LIBRARIES selfmotion_fallback_planner_core TIMEOUT 120)

# configs/in_plane_obstacle.yaml run by the CLI in lockstep, with and without the fallback
# (DDS domains 104 and 105, UDP ports 47504-47507).
selfmotion_add_test(fallback_planner_end_to_end_test SOURCES end_to_end_test.cpp LIBRARIES selfmotion::runtime TIMEOUT 240)
target_include_directories(fallback_planner_end_to_end_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_dependencies(fallback_planner_end_to_end_test selfmotion_cli selfmotion_fallback_planner selfmotion_controller
  selfmotion_trajectory selfmotion_task_monitor selfmotion_arm_simulator selfmotion_ppseco_driver
  selfmotion_depth_sensor selfmotion_octomap_fusion selfmotion_distance_monitor selfmotion_recorder
  selfmotion_nullspace_avoidance selfmotion_inverse_dynamics selfmotion_joint_trajectory)

# The trajectory's side of the hand-over (fallback hold, a path that finishes the task).
selfmotion_add_test(fallback_planner_hand_over_test SOURCES hand_over_test.cpp LIBRARIES selfmotion_trajectory_core TIMEOUT 60)
