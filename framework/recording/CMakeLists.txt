# selfmotion_recording: the recording format (docs/components/recorder.md): the recorder's CSV
# columns per message type (csv_format.hpp, header-only, what the recorder writes) and the reader
# that parses them back (csv_reader.hpp, the viewer's replay). The message types only.
add_library(selfmotion_recording SHARED csv_reader.cpp)
add_library(selfmotion::recording ALIAS selfmotion_recording)
target_include_directories(selfmotion_recording PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/framework/include>)
target_link_libraries(selfmotion_recording PUBLIC selfmotion::runtime)
target_compile_options(selfmotion_recording PRIVATE ${SELFMOTION_WARNINGS})
