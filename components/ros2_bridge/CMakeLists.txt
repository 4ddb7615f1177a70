# The ROS 2 message types (idl/ros2_msgs.idl, ROS 2's dds_ names) compiled by idlc into a static
# library of their own: the plugin and its tests link it; nothing else in the runtime knows them.
idlc_generate(TARGET selfmotion_ros2_msgs_idl
  FILES ${CMAKE_CURRENT_SOURCE_DIR}/idl/ros2_msgs.idl
  DEFAULT_EXTENSIBILITY final
  WARNINGS no-implicit-extensibility)
add_library(selfmotion_ros2_msgs STATIC)
target_link_libraries(selfmotion_ros2_msgs PRIVATE selfmotion_ros2_msgs_idl PUBLIC CycloneDDS::ddsc)
target_include_directories(selfmotion_ros2_msgs PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}>)
set_target_properties(selfmotion_ros2_msgs PROPERTIES LINKER_LANGUAGE C POSITION_INDEPENDENT_CODE ON
  C_VISIBILITY_PRESET hidden)

selfmotion_add_plugin(ros2_bridge SOURCES ros2_bridge.cpp LIBRARIES selfmotion::arm selfmotion_ros2_msgs)
