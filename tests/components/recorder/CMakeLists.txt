selfmotion_add_test(recorder_csv_test SOURCES csv_format_test.cpp LIBRARIES selfmotion::runtime TIMEOUT 60)
target_include_directories(recorder_csv_test PRIVATE ${PROJECT_SOURCE_DIR}/components/recorder)

# Graphs with the recorder run by the CLI (domains 21, 23, 24).
selfmotion_add_test(recorder_graph_test SOURCES recorder_test.cpp LIBRARIES selfmotion::runtime TIMEOUT 120)
target_include_directories(recorder_graph_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_dependencies(recorder_graph_test selfmotion_cli selfmotion_recorder selfmotion_ping)

# The MCAP file's CDR encoders and framing (no DDS participant).
selfmotion_add_test(recorder_mcap_cdr_test SOURCES mcap_cdr_test.cpp
  ${PROJECT_SOURCE_DIR}/components/recorder/cyclone_cdr.cpp ${PROJECT_SOURCE_DIR}/components/recorder/mcap_writer.cpp
  LIBRARIES selfmotion::runtime TIMEOUT 60)
target_include_directories(recorder_mcap_cdr_test PRIVATE ${PROJECT_SOURCE_DIR}/components/recorder)

