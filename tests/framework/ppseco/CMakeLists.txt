# Tests of framework/ppseco: four GoogleTest binaries and a bounded libFuzzer run.
selfmotion_add_test(ppseco_codec_test
  SOURCES crc32c_test.cpp codec_layout_test.cpp codec_roundtrip_test.cpp codec_errors_test.cpp
  LIBRARIES selfmotion::ppseco
  LABELS ppseco
  TIMEOUT 60)
selfmotion_add_test(ppseco_transport_test
  SOURCES udp_transport_test.cpp device_transport_test.cpp in_process_link_test.cpp
  LIBRARIES selfmotion::ppseco
  LABELS ppseco
  TIMEOUT 60)
selfmotion_add_test(ppseco_driver_test
  SOURCES driver_state_machine_test.cpp driver_invariants_test.cpp command_builder_test.cpp
          link_counters_test.cpp
  LIBRARIES selfmotion::ppseco
  LABELS ppseco
  TIMEOUT 60)

# Its own binary: it replaces the global operator new to count allocations.
selfmotion_add_test(ppseco_realtime_test
  SOURCES realtime_test.cpp
  LIBRARIES selfmotion::ppseco
  LABELS ppseco
  TIMEOUT 60)

# --- decoder fuzzing (libFuzzer + ASan + UBSan) ---
# clang is a declared dependency (.ci/setup). Without it the fuzz run would silently be missing,
# so configuration stops here instead.
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  set(ppseco_clangxx ${CMAKE_CXX_COMPILER})
else()
  find_program(SELFMOTION_CLANGXX NAMES clang++ clang++-14 HINTS /usr/bin)
  set(ppseco_clangxx ${SELFMOTION_CLANGXX})
endif()
if(NOT ppseco_clangxx)
  message(FATAL_ERROR "tests/framework/ppseco: clang++ not found; the PPSeCo decoder fuzz test "
    "needs clang with libFuzzer (Debian: clang libclang-rt-14-dev, see .ci/setup), or configure "
    "with -DSELFMOTION_BUILD_TESTS=OFF")
endif()

# Probe once per compiler, so a missing libFuzzer runtime is reported here, not as a link error.
if(NOT SELFMOTION_PPSECO_FUZZ_PROBED STREQUAL ppseco_clangxx)
  set(probe_source ${CMAKE_CURRENT_BINARY_DIR}/fuzz_probe.cpp)
  file(WRITE ${probe_source} "#include <cstddef>\n#include <cstdint>\n"
    "extern \"C\" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }\n")
  execute_process(
    COMMAND ${ppseco_clangxx} -fsanitize=fuzzer,address,undefined ${probe_source}
            -o ${CMAKE_CURRENT_BINARY_DIR}/fuzz_probe
    RESULT_VARIABLE probe_result OUTPUT_VARIABLE probe_output ERROR_VARIABLE probe_output)
  if(NOT probe_result EQUAL 0)
    message(FATAL_ERROR "tests/framework/ppseco: ${ppseco_clangxx} cannot link a libFuzzer "
      "target with -fsanitize=fuzzer,address,undefined (Debian: install libclang-rt-14-dev):\n"
      "${probe_output}")
  endif()
  set(SELFMOTION_PPSECO_FUZZ_PROBED ${ppseco_clangxx} CACHE INTERNAL "clang++ that links libFuzzer")
endif()

get_target_property(ppseco_codec_sources selfmotion_ppseco SELFMOTION_CODEC_SOURCES)
get_target_property(ppseco_include_dir selfmotion_ppseco SELFMOTION_INCLUDE_DIR)
get_target_property(ppseco_source_dir selfmotion_ppseco SOURCE_DIR)
file(GLOB ppseco_headers CONFIGURE_DEPENDS
  ${ppseco_include_dir}/selfmotion/ppseco/*.hpp ${ppseco_source_dir}/*.hpp)
set(ppseco_fuzzer ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/ppseco_fuzz_decoders)
# A custom command cannot evaluate $<COMPILE_LANGUAGE:CXX>: keep the plain flags, add the C++ one.
string(GENEX_STRIP "${SELFMOTION_WARNINGS}" ppseco_fuzz_warnings)
list(APPEND ppseco_fuzz_warnings -Wnon-virtual-dtor)
add_custom_command(OUTPUT ${ppseco_fuzzer}
  COMMAND ${ppseco_clangxx} -std=c++20 -O1 -g -fno-omit-frame-pointer
          -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
          ${ppseco_fuzz_warnings} -I${ppseco_include_dir}
          ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_decoders.cpp ${ppseco_codec_sources} -o ${ppseco_fuzzer}
  DEPENDS fuzz_decoders.cpp ${ppseco_codec_sources} ${ppseco_headers}
  COMMENT "Building the PPSeCo decoder fuzzer with clang, ASan and UBSan"
  VERBATIM)
add_custom_target(ppseco_fuzz_decoders ALL DEPENDS ${ppseco_fuzzer})

add_executable(ppseco_fuzz_seeds fuzz_seeds.cpp)
target_link_libraries(ppseco_fuzz_seeds PRIVATE selfmotion::ppseco)
target_compile_options(ppseco_fuzz_seeds PRIVATE ${SELFMOTION_WARNINGS})

set(ppseco_corpus ${CMAKE_CURRENT_BINARY_DIR}/fuzz_corpus)
add_test(NAME ppseco_fuzz_seeds COMMAND ppseco_fuzz_seeds ${ppseco_corpus})
set_tests_properties(ppseco_fuzz_seeds PROPERTIES
  FIXTURES_SETUP ppseco_fuzz_corpus LABELS ppseco TIMEOUT 30)
# Bounded run; any crash, sanitizer report, leak or re-encode mismatch fails the test.
add_test(NAME ppseco_fuzz_decoders
  COMMAND ${ppseco_fuzzer} -max_total_time=15 -rss_limit_mb=2048 -timeout=5
          -print_final_stats=1 -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/ ${ppseco_corpus}
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(ppseco_fuzz_decoders PROPERTIES
  FIXTURES_REQUIRED ppseco_fuzz_corpus LABELS "ppseco;fuzz" TIMEOUT 60)
