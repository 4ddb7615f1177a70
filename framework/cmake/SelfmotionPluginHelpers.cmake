# Building plugins out of tree, against an installed selfmotion (docs/PLUGINS.md). Loaded by
# find_package(selfmotion).
#
#   selfmotion_add_control_law(NAME SOURCES src.cpp... [CLASS ns::Law HEADER law.hpp]
#                              [LIBRARIES lib...] [OUTPUT_DIRECTORY dir] [ABI_VERSION n])
#   selfmotion_add_component(NAME ...same arguments...)
#
# Builds the MODULE library libselfmotion_<NAME>.so (target <NAME>) into OUTPUT_DIRECTORY
# (default: <build>/lib/selfmotion/plugins; put that folder on SELFMOTION_PLUGIN_PATH), linked
# to selfmotion::runtime (and selfmotion::control for a law), C++20, symbols hidden but the
# entry points. With CLASS and HEADER the entry points (SELFMOTION_CONTROL_LAW(CLASS) or
# SELFMOTION_COMPONENT(CLASS)) are generated; without them one of SOURCES must define them.
# Compile definitions:
#   SELFMOTION_PLUGIN_ABI_VERSION  the installed runtime's plugin ABI (the loader refuses any other);
#                                  ABI_VERSION stamps another one, only to test that refusal
#   SELFMOTION_PLUGIN_NAME         "<NAME>", for the manifest: ManifestBuilder(SELFMOTION_PLUGIN_NAME, ...)
# `cmake --install` of the project puts the plugin in <prefix>/lib/selfmotion/plugins.

function(_selfmotion_add_user_plugin function kind name)
  cmake_parse_arguments(P "" "CLASS;HEADER;OUTPUT_DIRECTORY;ABI_VERSION" "SOURCES;LIBRARIES" ${ARGN})
  if(P_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "${function}(${name}): unknown arguments '${P_UNPARSED_ARGUMENTS}'")
  endif()
  if(NOT name MATCHES "^[A-Za-z][A-Za-z0-9_]*$")
    message(FATAL_ERROR "${function}: expected a plugin name of letters, digits and '_', got '${name}'")
  endif()
  if(NOT P_SOURCES)
    message(FATAL_ERROR "${function}(${name}): expected SOURCES")
  endif()
  if((P_CLASS AND NOT P_HEADER) OR (P_HEADER AND NOT P_CLASS))
    message(FATAL_ERROR "${function}(${name}): CLASS and HEADER go together (the generated entry "
                        "points include HEADER and export CLASS)")
  endif()
  set(abi ${SELFMOTION_PLUGIN_ABI_VERSION})
  if(DEFINED P_ABI_VERSION)
    set(abi ${P_ABI_VERSION})
  endif()
  if(NOT abi MATCHES "^[0-9]+$")
    message(FATAL_ERROR "${function}(${name}): expected an ABI version number, got '${abi}'")
  endif()

  set(sources ${P_SOURCES})
  if(P_CLASS)
    get_filename_component(SELFMOTION_ENTRY_HEADER ${P_HEADER} ABSOLUTE BASE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
    if(NOT EXISTS ${SELFMOTION_ENTRY_HEADER})
      message(FATAL_ERROR "${function}(${name}): HEADER ${SELFMOTION_ENTRY_HEADER} does not exist")
    endif()
    set(SELFMOTION_ENTRY_FUNCTION ${function})
    set(SELFMOTION_ENTRY_NAME ${name})
    set(SELFMOTION_ENTRY_ABI ${abi})
    set(SELFMOTION_ENTRY_CLASS ${P_CLASS})
    if(kind STREQUAL "law")
      set(SELFMOTION_ENTRY_API selfmotion/control/control_law.hpp)
      set(SELFMOTION_ENTRY_MACRO SELFMOTION_CONTROL_LAW)
    else()
      set(SELFMOTION_ENTRY_API selfmotion/runtime/component.hpp)
      set(SELFMOTION_ENTRY_MACRO SELFMOTION_COMPONENT)
    endif()
    set(entry ${CMAKE_CURRENT_BINARY_DIR}/selfmotion_${name}_entry.cpp)
    configure_file(${_SELFMOTION_HELPERS_DIR}/selfmotion_plugin_entry.cpp.in ${entry} @ONLY)
    list(APPEND sources ${entry})
  endif()

  set(out ${P_OUTPUT_DIRECTORY})
  if(NOT out)
    set(out ${CMAKE_BINARY_DIR}/lib/selfmotion/plugins)
  endif()

  add_library(${name} MODULE ${sources})
  target_link_libraries(${name} PRIVATE selfmotion::runtime ${P_LIBRARIES})
  if(kind STREQUAL "law")
    target_link_libraries(${name} PRIVATE selfmotion::control)
  endif()
  target_compile_features(${name} PRIVATE cxx_std_20)
  target_compile_definitions(${name} PRIVATE
    SELFMOTION_PLUGIN_ABI_VERSION=${abi}
    SELFMOTION_PLUGIN_NAME="${name}")
  set_target_properties(${name} PROPERTIES
    OUTPUT_NAME selfmotion_${name}
    PREFIX lib
    LIBRARY_OUTPUT_DIRECTORY ${out}
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    POSITION_INDEPENDENT_CODE ON)
  install(TARGETS ${name} LIBRARY DESTINATION lib/selfmotion/plugins)
endfunction()

# The folder of this file, for the entry-point template installed beside it.
set(_SELFMOTION_HELPERS_DIR ${CMAKE_CURRENT_LIST_DIR})

function(selfmotion_add_control_law name)
  _selfmotion_add_user_plugin(selfmotion_add_control_law law ${name} ${ARGN})
endfunction()

function(selfmotion_add_component name)
  _selfmotion_add_user_plugin(selfmotion_add_component component ${name} ${ARGN})
endfunction()
