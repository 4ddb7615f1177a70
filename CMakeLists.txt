cmake_minimum_required(VERSION 3.22)
# C is in the language list because Cyclone's idlc generates C sources for the message types.
project(selfmotion VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Numeric code in a Debug build is about 100x slower: Release unless asked otherwise.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SELFMOTION_BUILD_TESTS "Build the test suite" ON)
option(SELFMOTION_BUILD_BENCHMARKS "Build the benchmarks" ON)

# Every plugin library lands in one folder of the build tree, which is on the default search path.
set(SELFMOTION_PLUGIN_BUILD_DIR ${CMAKE_BINARY_DIR}/lib/selfmotion/plugins)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

set(SELFMOTION_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wno-unused-parameter
  $<$<COMPILE_LANGUAGE:CXX>:-Wnon-virtual-dtor>)

# Sanitized builds: -DSELFMOTION_SANITIZE=address,undefined or =thread adds the flags to every
# target of the tree (libraries, plugins, tests, the CLI); UBSan does not recover, so a finding
# fails its test. The tests get the runtime options (and TSan the suppressions for the
# uninstrumented system libraries) from tests/CMakeLists.txt. See docs/SANITIZERS.md.
set(SELFMOTION_SANITIZE "" CACHE STRING "sanitizers for every target: address,undefined | thread | empty")
if(SELFMOTION_SANITIZE)
  string(REPLACE "," ";" _sanitizers "${SELFMOTION_SANITIZE}")
  foreach(s ${_sanitizers})
    if(NOT s MATCHES "^(address|undefined|thread|leak)$")
      message(FATAL_ERROR "SELFMOTION_SANITIZE: unknown sanitizer '${s}' (address, undefined, thread, leak)")
    endif()
  endforeach()
  if("thread" IN_LIST _sanitizers AND ("address" IN_LIST _sanitizers OR "leak" IN_LIST _sanitizers))
    message(FATAL_ERROR "SELFMOTION_SANITIZE: thread does not combine with address or leak")
  endif()
  set(SELFMOTION_SANITIZE_FLAGS -fsanitize=${SELFMOTION_SANITIZE} -fno-omit-frame-pointer)
  if("undefined" IN_LIST _sanitizers)
    list(APPEND SELFMOTION_SANITIZE_FLAGS -fno-sanitize-recover=all)
  endif()
  # -O1: the usual level for sanitizers, and about half the compile time of -O3 on a loaded
  # 2-core machine; -g1: line tables for the reports' stacks.
  add_compile_options(${SELFMOTION_SANITIZE_FLAGS} -O1 -g1)
  add_link_options(${SELFMOTION_SANITIZE_FLAGS})
endif()

find_package(Threads REQUIRED)
find_package(CycloneDDS REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)

include(framework/cmake/Selfmotion.cmake)

if(SELFMOTION_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()

add_subdirectory(framework)
# Every plugin target joins this one, so building the CLI builds the plugins it loads.
add_custom_target(selfmotion_plugins)
add_subdirectory(components)
add_subdirectory(plugins)
add_subdirectory(apps)
# Install rules and the find_package(selfmotion) package for out-of-tree plugins.
include(framework/cmake/SelfmotionInstall.cmake)
if(SELFMOTION_BUILD_TESTS)
  add_subdirectory(tests)
endif()
