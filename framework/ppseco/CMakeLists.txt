# selfmotion_ppseco: the PPSeCo bus between host and joints (docs/PPSECO.md): frame codec,
# CRC-32C, transports (UDP, character device, in-process), link counters and the driver's state machine.
# Standard library and POSIX only, so the simulator and the driver can both link it.
add_library(selfmotion_ppseco SHARED
  command_builder.cpp
  command_codec.cpp
  crc32c.cpp
  device_transport.cpp
  driver_state_machine.cpp
  enumeration_codec.cpp
  frame_header.cpp
  in_process_link.cpp
  link_counters.cpp
  status_codec.cpp
  transport.cpp
  udp_transport.cpp)
add_library(selfmotion::ppseco ALIAS selfmotion_ppseco)
target_include_directories(selfmotion_ppseco PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/../include>)
target_compile_options(selfmotion_ppseco PRIVATE ${SELFMOTION_WARNINGS})
target_compile_features(selfmotion_ppseco PUBLIC cxx_std_20)

# The decoder fuzz target (tests/framework/ppseco) compiles these itself with clang and sanitizers.
set_property(TARGET selfmotion_ppseco PROPERTY SELFMOTION_INCLUDE_DIR
  ${CMAKE_CURRENT_SOURCE_DIR}/../include)
set_property(TARGET selfmotion_ppseco PROPERTY SELFMOTION_CODEC_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/command_codec.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/crc32c.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/enumeration_codec.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/frame_header.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/status_codec.cpp)
