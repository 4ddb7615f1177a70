# What `cmake --install` puts under the prefix, and the CMake package out-of-tree plugins build
# against (docs/PLUGINS.md). Included once from the top-level CMakeLists.txt after every target
# exists. Layout, relative to any prefix (nothing absolute is recorded, so the tree can move):
#   bin/selfmotion                          the CLI
#   <libdir>/libselfmotion_*.so             runtime, msgs, arm, control, geometry, scene, ppseco, sim,
#                                           recording, testing
#   <libdir>/libselfmotion_conformance.a    the control-law conformance suite (with GoogleTest)
#   lib/selfmotion/plugins/*.so             the project's plugins (where the loader looks)
#   include/selfmotion/...                  public headers, and the generated selfmotion_msgs.h
#   <datadir>/selfmotion/idl/               the message IDL
#   <datadir>/selfmotion/configs/           graphs, robot descriptions, scenes
#   <libdir>/cmake/selfmotion/              selfmotionConfig.cmake, targets, plugin helpers
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# The loader searches <exe>/../lib/selfmotion/plugins, whatever the platform's libdir is.
set(SELFMOTION_INSTALL_PLUGINDIR lib/selfmotion/plugins)
set(SELFMOTION_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/selfmotion)

# Every RPATH points from the file to <libdir> relative to itself ($ORIGIN), so any prefix works;
# external libraries outside the system folders keep their absolute paths.
file(RELATIVE_PATH _bin_to_lib /${CMAKE_INSTALL_BINDIR} /${CMAKE_INSTALL_LIBDIR})
file(RELATIVE_PATH _plugins_to_lib /${SELFMOTION_INSTALL_PLUGINDIR} /${CMAKE_INSTALL_LIBDIR})

set(_libraries runtime msgs arm control geometry scene ppseco sim recording testing)
foreach(lib ${_libraries})
  set_target_properties(selfmotion_${lib} PROPERTIES
    EXPORT_NAME ${lib}
    INSTALL_RPATH "$ORIGIN"
    INSTALL_RPATH_USE_LINK_PATH TRUE)
  target_include_directories(selfmotion_${lib} PUBLIC $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
endforeach()
if(NOT TARGET selfmotion::msgs)
  add_library(selfmotion::msgs ALIAS selfmotion_msgs)
endif()
# The generated message header sits in include/selfmotion/msgs; messages.hpp includes it bare.
target_include_directories(selfmotion_msgs PUBLIC
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/selfmotion/msgs>)

install(TARGETS selfmotion_runtime selfmotion_msgs selfmotion_arm selfmotion_control
  selfmotion_geometry selfmotion_scene selfmotion_ppseco selfmotion_sim selfmotion_recording selfmotion_testing
  EXPORT selfmotionTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The conformance suite needs GoogleTest, which a user of the package may not have: an export
# set of its own, which selfmotionConfig.cmake loads when it finds GoogleTest. Its defaults
# (with_selfmotion_defaults) point into the prefix it is installed in, wherever that is moved.
if(TARGET selfmotion_conformance)
  set_target_properties(selfmotion_conformance PROPERTIES EXPORT_NAME conformance)
  target_include_directories(selfmotion_conformance PUBLIC $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_definitions(selfmotion_conformance INTERFACE
    $<INSTALL_INTERFACE:SELFMOTION_CONFORMANCE_PLUGIN_DIR="$<INSTALL_PREFIX>/${SELFMOTION_INSTALL_PLUGINDIR}">
    $<INSTALL_INTERFACE:SELFMOTION_CONFORMANCE_CONFIGS_DIR="$<INSTALL_PREFIX>/${CMAKE_INSTALL_DATADIR}/selfmotion/configs">)
  install(TARGETS selfmotion_conformance
    EXPORT selfmotionConformanceTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT selfmotionConformanceTargets
    NAMESPACE selfmotion::
    FILE selfmotionConformanceTargets.cmake
    DESTINATION ${SELFMOTION_INSTALL_CMAKEDIR})
endif()

set_target_properties(selfmotion_cli PROPERTIES
  INSTALL_RPATH "$ORIGIN/${_bin_to_lib}"
  INSTALL_RPATH_USE_LINK_PATH TRUE)
install(TARGETS selfmotion_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The project's plugins, as selfmotion_add_plugin listed them (test fixtures are not among them).
get_property(_plugins GLOBAL PROPERTY SELFMOTION_INSTALLED_PLUGINS)
foreach(plugin ${_plugins})
  set_target_properties(${plugin} PROPERTIES
    INSTALL_RPATH "$ORIGIN/${_plugins_to_lib}"
    INSTALL_RPATH_USE_LINK_PATH TRUE)
endforeach()
install(TARGETS ${_plugins} LIBRARY DESTINATION ${SELFMOTION_INSTALL_PLUGINDIR})

install(DIRECTORY ${PROJECT_SOURCE_DIR}/framework/include/selfmotion
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h")
install(FILES ${PROJECT_BINARY_DIR}/framework/selfmotion_msgs.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/selfmotion/msgs)
install(FILES ${PROJECT_SOURCE_DIR}/framework/msgs/selfmotion_msgs.idl
  DESTINATION ${CMAKE_INSTALL_DATADIR}/selfmotion/idl)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/configs/
  DESTINATION ${CMAKE_INSTALL_DATADIR}/selfmotion/configs)

# The package: targets selfmotion::<lib>, the plugin helpers, and the ABI version they stamp.
file(STRINGS ${PROJECT_SOURCE_DIR}/framework/include/selfmotion/runtime/manifest.hpp _abi_line
  REGEX "^#define SELFMOTION_PLUGIN_ABI_VERSION [0-9]+$")
string(REGEX REPLACE ".* ([0-9]+)$" "\\1" SELFMOTION_PLUGIN_ABI_VERSION "${_abi_line}")
if(NOT SELFMOTION_PLUGIN_ABI_VERSION MATCHES "^[0-9]+$")
  message(FATAL_ERROR "framework/include/selfmotion/runtime/manifest.hpp: expected "
                      "'#define SELFMOTION_PLUGIN_ABI_VERSION N', got '${_abi_line}'")
endif()

install(EXPORT selfmotionTargets
  NAMESPACE selfmotion::
  FILE selfmotionTargets.cmake
  DESTINATION ${SELFMOTION_INSTALL_CMAKEDIR})
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/selfmotionConfig.cmake.in
  ${PROJECT_BINARY_DIR}/cmake/selfmotionConfig.cmake
  INSTALL_DESTINATION ${SELFMOTION_INSTALL_CMAKEDIR}
  PATH_VARS CMAKE_INSTALL_BINDIR CMAKE_INSTALL_DATADIR SELFMOTION_INSTALL_PLUGINDIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cmake/selfmotionConfigVersion.cmake
  VERSION ${PROJECT_VERSION}
  COMPATIBILITY SameMinorVersion)
install(FILES
  ${PROJECT_BINARY_DIR}/cmake/selfmotionConfig.cmake
  ${PROJECT_BINARY_DIR}/cmake/selfmotionConfigVersion.cmake
  ${CMAKE_CURRENT_LIST_DIR}/SelfmotionPluginHelpers.cmake
  ${CMAKE_CURRENT_LIST_DIR}/SelfmotionMujoco.cmake
  ${CMAKE_CURRENT_LIST_DIR}/selfmotion_plugin_entry.cpp.in
  DESTINATION ${SELFMOTION_INSTALL_CMAKEDIR})
