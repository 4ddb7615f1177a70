add_library(selfmotion_runtime SHARED
  dds.cpp
  graph_hosts.cpp
  graph_loader.cpp
  graph_validator.cpp
  manifest.cpp
  messages.cpp
  parameters.cpp
  plugin_loader.cpp
  ports.cpp
  runtime.cpp)
add_library(selfmotion::runtime ALIAS selfmotion_runtime)
target_include_directories(selfmotion_runtime PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/framework/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/framework>)
target_link_libraries(selfmotion_runtime
  PUBLIC selfmotion_msgs CycloneDDS::ddsc yaml-cpp spdlog::spdlog Threads::Threads
  PRIVATE ${CMAKE_DL_LIBS})
target_compile_options(selfmotion_runtime PRIVATE ${SELFMOTION_WARNINGS})
