# The recording format the recorder writes (framework/include/selfmotion/recording/).
selfmotion_add_test(recorder_csv_test SOURCES csv_format_test.cpp LIBRARIES selfmotion::recording TIMEOUT 60)

# Graphs with the recorder run by the CLI (domains 21, 23, 24).
selfmotion_add_test(recorder_graph_test SOURCES recorder_test.cpp LIBRARIES selfmotion::runtime TIMEOUT 120)
target_include_directories(recorder_graph_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_dependencies(recorder_graph_test selfmotion_cli selfmotion_recorder selfmotion_ping)
