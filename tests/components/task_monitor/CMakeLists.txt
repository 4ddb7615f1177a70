# The plugin through the real loader, driven in-process on DDS (domain 174): the judge's cases.
selfmotion_add_test(task_monitor_component_test SOURCES component_test.cpp
                    LIBRARIES selfmotion::testing selfmotion::arm TIMEOUT 120)
target_include_directories(task_monitor_component_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_dependencies(task_monitor_component_test selfmotion_task_monitor)
