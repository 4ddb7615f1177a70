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

selfmotion_add_test(runtime_duration_histogram_test SOURCES duration_histogram_test.cpp LIBRARIES selfmotion::runtime)
# The node threads' wake-up signal (selfmotion/runtime/wakeup.hpp).
selfmotion_add_test(runtime_wakeup_test SOURCES wakeup_test.cpp LIBRARIES selfmotion::runtime)
# InputPort's takes on real readers.
selfmotion_add_test(runtime_ports_test SOURCES ports_test.cpp LIBRARIES selfmotion::runtime)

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

# The manifests' rules through `selfmotion validate`, `run` and the Runtime, on the project's
# plugins and configs/solar_panel.yaml.
selfmotion_add_test(runtime_rules_test SOURCES rules_test.cpp LIBRARIES selfmotion::runtime TIMEOUT 240)
add_dependencies(runtime_rules_test selfmotion_cli selfmotion_plugins)
set_tests_properties(runtime_rules_test PROPERTIES LABELS runtime)

# The graph's robot:, world:, known: sections and the truth firewall, on the project's plugins
# and configs/.
selfmotion_add_test(runtime_sections_test SOURCES sections_test.cpp LIBRARIES selfmotion::runtime TIMEOUT 240)
add_dependencies(runtime_sections_test selfmotion_cli selfmotion_plugins)
set_tests_properties(runtime_sections_test PROPERTIES LABELS runtime)

# --- graph loader fuzzing (libFuzzer + ASan + UBSan) ---
# Not in a SELFMOTION_SANITIZE build: the fuzzer links this build's runtime library, and clang's
# ASan runtime refuses a library instrumented by GCC's ("incompatible ASan runtimes"). It is an
# ASan+UBSan build of its own in every other build.
if(NOT SELFMOTION_SANITIZE)
# The loader, hosts parser and validator are compiled with clang and the sanitizers into the
# fuzzer; the rest of the runtime (manifests, messages, plugin loader) comes from the library,
# whose plugins the validator loads. clang is a declared dependency (.ci/setup): without it the
# fuzz run would silently be missing, so configuration stops here instead.
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  set(graph_fuzz_clangxx ${CMAKE_CXX_COMPILER})
else()
  find_program(SELFMOTION_CLANGXX NAMES clang++ clang++-14 HINTS /usr/bin)
  set(graph_fuzz_clangxx ${SELFMOTION_CLANGXX})
endif()
if(NOT graph_fuzz_clangxx)
  message(FATAL_ERROR "tests/framework/runtime: clang++ not found; the graph loader fuzz test "
    "needs clang with libFuzzer (Debian: clang libclang-rt-14-dev, see .ci/setup), or configure "
    "with -DSELFMOTION_BUILD_TESTS=OFF")
endif()
# Probe once per compiler, so a missing libFuzzer runtime is reported here, not as a link error.
if(NOT SELFMOTION_GRAPH_FUZZ_PROBED STREQUAL graph_fuzz_clangxx)
  set(probe_source ${CMAKE_CURRENT_BINARY_DIR}/fuzz_probe.cpp)
  file(WRITE ${probe_source} "#include <cstddef>\n#include <cstdint>\n"
    "extern \"C\" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }\n")
  execute_process(
    COMMAND ${graph_fuzz_clangxx} -fsanitize=fuzzer,address,undefined ${probe_source}
            -o ${CMAKE_CURRENT_BINARY_DIR}/fuzz_probe
    RESULT_VARIABLE probe_result OUTPUT_VARIABLE probe_output ERROR_VARIABLE probe_output)
  if(NOT probe_result EQUAL 0)
    message(FATAL_ERROR "tests/framework/runtime: ${graph_fuzz_clangxx} cannot link a libFuzzer "
      "target with -fsanitize=fuzzer,address,undefined (Debian: install libclang-rt-14-dev):\n"
      "${probe_output}")
  endif()
  set(SELFMOTION_GRAPH_FUZZ_PROBED ${graph_fuzz_clangxx} CACHE INTERNAL "clang++ that links libFuzzer")
endif()

set(graph_fuzz_runtime_dir ${PROJECT_SOURCE_DIR}/framework/runtime)
set(graph_fuzz_sources ${graph_fuzz_runtime_dir}/graph_loader.cpp ${graph_fuzz_runtime_dir}/graph_hosts.cpp
    ${graph_fuzz_runtime_dir}/graph_validator.cpp)
file(GLOB graph_fuzz_headers CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/framework/include/selfmotion/runtime/*.hpp ${graph_fuzz_runtime_dir}/*.hpp)
set(graph_fuzzer ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/runtime_fuzz_graph_loader)
# /usr/include as -I would reorder the system headers under clang: it is searched anyway.
set(graph_fuzz_includes
    $<FILTER:$<TARGET_PROPERTY:selfmotion_runtime,INTERFACE_INCLUDE_DIRECTORIES>,EXCLUDE,^/usr/include/?$>)
set(graph_fuzz_defines $<TARGET_PROPERTY:selfmotion_runtime,INTERFACE_COMPILE_DEFINITIONS>)
# A custom command cannot evaluate $<COMPILE_LANGUAGE:CXX>: keep the plain flags, add the C++ one.
string(GENEX_STRIP "${SELFMOTION_WARNINGS}" graph_fuzz_warnings)
list(APPEND graph_fuzz_warnings -Wnon-virtual-dtor)
add_custom_command(OUTPUT ${graph_fuzzer}
  COMMAND ${graph_fuzz_clangxx} -std=c++20 -O1 -g -fno-omit-frame-pointer
          -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
          ${graph_fuzz_warnings} "-I$<JOIN:${graph_fuzz_includes},;-I>"
          "$<$<BOOL:${graph_fuzz_defines}>:-D$<JOIN:${graph_fuzz_defines},;-D>>"
          -DFIXTURE_PLUGIN_DIR="${FIXTURES}/good"
          ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_graph_loader.cpp ${graph_fuzz_sources}
          $<TARGET_FILE:selfmotion_runtime> $<TARGET_FILE:yaml-cpp> $<TARGET_FILE:CycloneDDS::ddsc>
          $<TARGET_FILE:spdlog::spdlog> -Wl,-rpath,$<TARGET_FILE_DIR:selfmotion_runtime>
          -o ${graph_fuzzer}
  DEPENDS fuzz_graph_loader.cpp ${graph_fuzz_sources} ${graph_fuzz_headers} selfmotion_runtime
  COMMENT "Building the graph loader fuzzer with clang, ASan and UBSan"
  COMMAND_EXPAND_LISTS
  VERBATIM)
add_custom_target(runtime_fuzz_graph_loader ALL DEPENDS ${graph_fuzzer})
add_dependencies(runtime_fuzz_graph_loader fixture_status_sink fixture_throws_on_configure)

set(graph_fuzz_work ${CMAKE_CURRENT_BINARY_DIR}/graph_fuzz)
add_test(NAME runtime_fuzz_graph_seeds
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${graph_fuzz_work}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_graph_seeds.cmake)
set_tests_properties(runtime_fuzz_graph_seeds PROPERTIES
  FIXTURES_SETUP runtime_fuzz_graph_corpus LABELS runtime TIMEOUT 30)
# Bounded run; any crash, hang, sanitizer report, leak, uncaught exception or diagnostic without
# its place fails the test. New inputs go to the (emptied) corpus folder, the seeds stay as they are.
add_test(NAME runtime_fuzz_graph_loader
  COMMAND ${graph_fuzzer} -max_total_time=20 -rss_limit_mb=2048 -timeout=5 -print_final_stats=1
          -dict=${CMAKE_CURRENT_SOURCE_DIR}/fuzz_graph.dict -artifact_prefix=${graph_fuzz_work}/
          ${graph_fuzz_work}/corpus ${graph_fuzz_work}/seeds ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_corpus
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(runtime_fuzz_graph_loader PROPERTIES
  FIXTURES_REQUIRED runtime_fuzz_graph_corpus LABELS "runtime;fuzz" TIMEOUT 60)
endif()
