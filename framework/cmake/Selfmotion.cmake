# CMake helpers shared by the project's own folders (and, once installed, by out-of-tree plugins).

# Adds every direct sub-folder of the current source folder that has a CMakeLists.txt.
function(selfmotion_add_subdirectories)
  file(GLOB _entries LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
  list(SORT _entries)
  foreach(d ${_entries})
    if(IS_DIRECTORY ${d} AND EXISTS ${d}/CMakeLists.txt)
      add_subdirectory(${d})
    endif()
  endforeach()
endfunction()

# selfmotion_add_plugin(NAME SOURCES... [LIBRARIES ...])
# Builds a component or control-law plugin: a shared library named libselfmotion_<NAME>.so in the
# plugin folder, exporting the entry points of SELFMOTION_COMPONENT / SELFMOTION_CONTROL_LAW.
function(selfmotion_add_plugin name)
  cmake_parse_arguments(P "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_library(selfmotion_${name} MODULE ${P_SOURCES})
  target_link_libraries(selfmotion_${name} PRIVATE selfmotion::runtime ${P_LIBRARIES})
  target_compile_options(selfmotion_${name} PRIVATE ${SELFMOTION_WARNINGS})
  set_target_properties(selfmotion_${name} PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY ${SELFMOTION_PLUGIN_BUILD_DIR}
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  if(TARGET selfmotion_plugins)
    add_dependencies(selfmotion_plugins selfmotion_${name})
  endif()
  # `cmake --install` installs every plugin but the test fixtures (SelfmotionInstall.cmake).
  file(RELATIVE_PATH _from_root ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  if(NOT _from_root MATCHES "^tests(/|$)")
    set_property(GLOBAL APPEND PROPERTY SELFMOTION_INSTALLED_PLUGINS selfmotion_${name})
  endif()
endfunction()

# selfmotion_add_test(NAME SOURCES... [LIBRARIES ...]): a GoogleTest binary registered with CTest.
function(selfmotion_add_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBRARIES;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main ${T_LIBRARIES})
  # tests/support/ (process runner, allocation and lock counters) is shared by every test.
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_options(${name} PRIVATE ${SELFMOTION_WARNINGS})
  target_compile_definitions(${name} PRIVATE
    SELFMOTION_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    SELFMOTION_BINARY_DIR="${CMAKE_BINARY_DIR}")
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  # Sanitized code runs 2-10x slower: the test's limit and the limits it sets on the processes it
  # starts (tests/support/process.hpp) are scaled alike. Simulated-time bounds are not.
  if(SELFMOTION_SANITIZE)
    math(EXPR T_TIMEOUT "${T_TIMEOUT} * 4")
    target_compile_definitions(${name} PRIVATE SELFMOTION_TEST_TIME_SCALE=4)
  endif()
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES TIMEOUT ${T_TIMEOUT} LABELS "${T_LABELS}")
endfunction()
