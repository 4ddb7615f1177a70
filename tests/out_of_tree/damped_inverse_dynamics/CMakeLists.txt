# An out-of-tree control law and component: everything they need comes from find_package(selfmotion).
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<selfmotion prefix> && cmake --build build
#   SELFMOTION_PLUGIN_PATH=$PWD/build/lib/selfmotion/plugins <prefix>/bin/selfmotion plugins --describe damped_inverse_dynamics
cmake_minimum_required(VERSION 3.22)
project(damped_inverse_dynamics LANGUAGES CXX)

find_package(selfmotion 0.1 REQUIRED)

# One translation unit per plugin (source + generated entry points): half the compile time.
set(CMAKE_UNITY_BUILD ON)

selfmotion_add_control_law(damped_inverse_dynamics
  SOURCES damped_inverse_dynamics.cpp
  CLASS lab::DampedInverseDynamics
  HEADER damped_inverse_dynamics.hpp)

selfmotion_add_component(joint_speed
  SOURCES joint_speed.cpp
  CLASS lab::JointSpeed
  HEADER joint_speed.hpp)

# For tests/out_of_tree: plugins the loader must refuse, built unoptimised (they never run).
option(EXAMPLE_REFUSED_VARIANTS "also build the law with a foreign plugin ABI, and the component as 'relay'" OFF)
if(EXAMPLE_REFUSED_VARIANTS)
  math(EXPR foreign_abi "${SELFMOTION_PLUGIN_ABI_VERSION} + 1000")
  selfmotion_add_control_law(damped_inverse_dynamics_foreign_abi
    SOURCES damped_inverse_dynamics.cpp
    CLASS lab::DampedInverseDynamics
    HEADER damped_inverse_dynamics.hpp
    OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/foreign_abi
    ABI_VERSION ${foreign_abi})
  # A user's component declaring the name of a built-in one.
  selfmotion_add_component(relay
    SOURCES joint_speed.cpp
    CLASS lab::JointSpeed
    HEADER joint_speed.hpp
    OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/shadowing)
  target_compile_options(damped_inverse_dynamics_foreign_abi PRIVATE -O0)
  target_compile_options(relay PRIVATE -O0)
endif()
