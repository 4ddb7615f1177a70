selfmotion_add_test(trajectory_profile_test SOURCES profile_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/malloc_counter.c LIBRARIES selfmotion_trajectory_core TIMEOUT 60)

# The plugin through the real loader, driven in-process on DDS (domain 20).
selfmotion_add_test(trajectory_component_test SOURCES component_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/malloc_counter.c LIBRARIES selfmotion::testing TIMEOUT 120)
target_include_directories(trajectory_component_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_dependencies(trajectory_component_test selfmotion_trajectory)

# A graph trajectory -> recorder run by the CLI, hold and resume sent over DDS (domain 22).
selfmotion_add_test(trajectory_end_to_end_test SOURCES end_to_end_test.cpp LIBRARIES selfmotion::runtime TIMEOUT 120)
target_include_directories(trajectory_end_to_end_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_dependencies(trajectory_end_to_end_test selfmotion_cli selfmotion_trajectory selfmotion_recorder)

# The pre-flight checks of the task against the arm (reach, start, feasibility).
selfmotion_add_test(trajectory_task_check_test SOURCES task_check_test.cpp LIBRARIES selfmotion_trajectory_core TIMEOUT 120)

# Goals received at run time (new_goal): the plugin through the real loader, in-process on DDS
# (domain 193), against the goal itself, the septic and finite differences.
selfmotion_add_test(trajectory_goal_test SOURCES goal_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/malloc_counter.c
                    LIBRARIES selfmotion::testing Eigen3::Eigen TIMEOUT 300)
add_dependencies(trajectory_goal_test selfmotion_trajectory)
