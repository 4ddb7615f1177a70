# Fixture plugins, each set in its own folder so tests choose what the search path sees.
set(FIXTURES ${CMAKE_CURRENT_BINARY_DIR}/fixture_plugins)
function(fixture_plugin target source folder)
  add_library(${target} MODULE fixtures/${source})
  target_link_libraries(${target} PRIVATE selfmotion::runtime)
  set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${FIXTURES}/${folder}
                                             CXX_VISIBILITY_PRESET hidden)
endfunction()
fixture_plugin(fixture_status_sink status_sink.cpp good)
fixture_plugin(fixture_throws_on_configure throws_on_configure.cpp good)
fixture_plugin(fixture_twin_a twin.cpp twins)
fixture_plugin(fixture_twin_b twin.cpp twins)
fixture_plugin(fixture_abi_mismatch abi_mismatch.cpp abi)
target_compile_definitions(fixture_abi_mismatch PRIVATE SELFMOTION_PLUGIN_ABI_VERSION=999)
fixture_plugin(fixture_no_entry_point no_entry_point.cpp no_entry)
set(FIXTURE_TARGETS fixture_status_sink fixture_throws_on_configure fixture_twin_a fixture_twin_b
    fixture_abi_mismatch fixture_no_entry_point)

selfmotion_add_test(runtime_parameters_test SOURCES parameters_test.cpp LIBRARIES selfmotion::runtime)

selfmotion_add_test(runtime_plugin_loader_test SOURCES plugin_loader_test.cpp LIBRARIES selfmotion::runtime)
target_compile_definitions(runtime_plugin_loader_test PRIVATE FIXTURE_PLUGIN_DIR="${FIXTURES}")
add_dependencies(runtime_plugin_loader_test ${FIXTURE_TARGETS} selfmotion_plugins)

selfmotion_add_test(runtime_graph_test SOURCES graph_test.cpp LIBRARIES selfmotion::runtime)
target_include_directories(runtime_graph_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(runtime_graph_test PRIVATE FIXTURE_PLUGIN_DIR="${FIXTURES}")
add_dependencies(runtime_graph_test ${FIXTURE_TARGETS} selfmotion_cli)

selfmotion_add_test(runtime_integration_test SOURCES integration_test.cpp LIBRARIES selfmotion::runtime
                    TIMEOUT 240)
target_include_directories(runtime_integration_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(runtime_integration_test PRIVATE FIXTURE_PLUGIN_DIR="${FIXTURES}")
add_dependencies(runtime_integration_test ${FIXTURE_TARGETS} selfmotion_cli)
