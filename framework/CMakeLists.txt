# The framework: the dataflow runtime, the message types, and the arm library.

# --- message types (IDL -> C via Cyclone's idlc) ---
idlc_generate(TARGET selfmotion_msgs_idl
  FILES ${CMAKE_CURRENT_SOURCE_DIR}/msgs/selfmotion_msgs.idl
  DEFAULT_EXTENSIBILITY final
  WARNINGS no-implicit-extensibility)
add_library(selfmotion_msgs SHARED)
target_link_libraries(selfmotion_msgs PUBLIC selfmotion_msgs_idl CycloneDDS::ddsc)
set_target_properties(selfmotion_msgs PROPERTIES LINKER_LANGUAGE C)

add_subdirectory(runtime)
foreach(sub arm ppseco control scene geometry)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
