# The framework: the dataflow runtime, the message types, and the libraries components share
# (arm, control, ppseco, scene, geometry, sim, recording; docs/ARCHITECTURE.md).

# --- message types (IDL -> C via Cyclone's idlc) ---
idlc_generate(TARGET selfmotion_msgs_idl
  FILES ${CMAKE_CURRENT_SOURCE_DIR}/msgs/selfmotion_msgs.idl
  DEFAULT_EXTENSIBILITY final
  WARNINGS no-implicit-extensibility)
# Compiled once into libselfmotion_msgs; linking the idlc target publicly would compile the
# generated C into every plugin again.
add_library(selfmotion_msgs SHARED)
target_link_libraries(selfmotion_msgs PRIVATE selfmotion_msgs_idl PUBLIC CycloneDDS::ddsc)
target_include_directories(selfmotion_msgs PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}>)
set_target_properties(selfmotion_msgs PROPERTIES LINKER_LANGUAGE C)

add_subdirectory(runtime)
foreach(sub arm ppseco control scene geometry sim recording testing)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
