# selfmotion_recording: the recording formats (docs/components/recorder.md): the recorder's CSV
# columns per message type (csv_format.hpp, header-only, what the recorder writes) and the reader
# that parses them back (csv_reader.hpp, the viewer's replay); the MCAP file (mcap_writer.hpp,
# mcap_reader.hpp), CDR by hand for the ROS 2 types (cdr.hpp) and by Cyclone for ours
# (cyclone_cdr.hpp). The message types only.
add_library(selfmotion_recording SHARED csv_reader.cpp mcap_writer.cpp mcap_reader.cpp cyclone_cdr.cpp)
add_library(selfmotion::recording ALIAS selfmotion_recording)
target_include_directories(selfmotion_recording PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/framework/include>)
target_link_libraries(selfmotion_recording PUBLIC selfmotion::runtime)
target_compile_options(selfmotion_recording PRIVATE ${SELFMOTION_WARNINGS})
