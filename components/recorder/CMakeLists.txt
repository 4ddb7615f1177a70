selfmotion_add_plugin(recorder SOURCES recorder.cpp mcap_recording.cpp LIBRARIES selfmotion::recording selfmotion::arm)

# The message catalogue's IDL text, the omgidl schema of the MCAP file's selfmotion channels.
# Regenerated when the IDL changes.
set(_idl ${PROJECT_SOURCE_DIR}/framework/msgs/selfmotion_msgs.idl)
set(_idl_header ${CMAKE_CURRENT_BINARY_DIR}/generated/selfmotion_msgs_idl_text.hpp)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_idl})
file(READ ${_idl} SELFMOTION_MSGS_IDL_TEXT)
configure_file(selfmotion_msgs_idl_text.hpp.in ${_idl_header} @ONLY)
target_include_directories(selfmotion_recorder PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
