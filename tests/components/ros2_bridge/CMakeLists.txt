# The bridge seen from ROS 2's side: graphs run by the CLI (domains 186 and 187, bus ports
# 47861-47862) against a plain Cyclone participant with the generated ROS 2 types.
selfmotion_add_test(ros2_bridge_test SOURCES ros2_bridge_test.cpp
                    LIBRARIES selfmotion::runtime selfmotion::arm selfmotion_ros2_msgs TIMEOUT 600)
# The CLI and the plugins of configs/solar_panel_ros2.yaml and of ping_bridge.yaml.
add_dependencies(ros2_bridge_test selfmotion_cli selfmotion_ros2_bridge selfmotion_ping selfmotion_arm_simulator
                 selfmotion_ppseco_driver selfmotion_depth_sensor selfmotion_octomap_fusion selfmotion_distance_monitor
                 selfmotion_trajectory selfmotion_controller selfmotion_task_monitor selfmotion_recorder
                 selfmotion_nullspace_avoidance selfmotion_inverse_dynamics)

# The plugin stepped in-process (domain 188): a step allocates no more than Cyclone's writes.
selfmotion_add_test(ros2_bridge_step_alloc_test
                    SOURCES step_alloc_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/malloc_counter.c
                    LIBRARIES selfmotion::runtime selfmotion::testing selfmotion_ros2_msgs TIMEOUT 60)
add_dependencies(ros2_bridge_step_alloc_test selfmotion_ros2_bridge)

# Issue 18's acceptance: configs/solar_panel_ros2.yaml run by the CLI (domain 194, bus ports
# 47887-47888); a PoseStamped written on rt/selfmotion/goal by a plain Cyclone participant takes
# the tool there (rt/tf and the summary).
selfmotion_add_test(ros2_goal_follow_test SOURCES goal_follow_test.cpp
                    LIBRARIES selfmotion::runtime selfmotion_ros2_msgs TIMEOUT 900)
add_dependencies(ros2_goal_follow_test selfmotion_cli selfmotion_ros2_bridge selfmotion_arm_simulator
                 selfmotion_ppseco_driver selfmotion_depth_sensor selfmotion_octomap_fusion selfmotion_distance_monitor
                 selfmotion_trajectory selfmotion_controller selfmotion_task_monitor selfmotion_recorder
                 selfmotion_nullspace_avoidance selfmotion_inverse_dynamics)
