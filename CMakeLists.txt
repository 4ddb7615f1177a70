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
