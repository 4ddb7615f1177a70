# Test support for components, in the tree and out of it (installed with the package,
# docs/PLUGINS.md):
#   selfmotion_testing      TestContext / TestNode / Endpoint: a component driven in process
#                           (selfmotion/testing/test_context.hpp); needs no test framework
add_library(selfmotion_testing SHARED test_context.cpp)
add_library(selfmotion::testing ALIAS selfmotion_testing)
target_include_directories(selfmotion_testing PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/framework/include>)
target_link_libraries(selfmotion_testing PUBLIC selfmotion::runtime)
target_compile_options(selfmotion_testing PRIVATE ${SELFMOTION_WARNINGS})
