# The recording format the recorder writes (framework/include/selfmotion/recording/).
selfmotion_add_test(recorder_csv_test SOURCES csv_format_test.cpp LIBRARIES selfmotion::recording TIMEOUT 60)

# Graphs with the recorder run by the CLI (domains 21, 23, 24).
selfmotion_add_test(recorder_graph_test SOURCES recorder_test.cpp LIBRARIES selfmotion::runtime TIMEOUT 120)
target_include_directories(recorder_graph_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_dependencies(recorder_graph_test selfmotion_cli selfmotion_recorder selfmotion_ping)

# The MCAP file's CDR encoders and framing (no DDS participant).
selfmotion_add_test(recorder_mcap_cdr_test SOURCES mcap_cdr_test.cpp LIBRARIES selfmotion::recording TIMEOUT 60)

# The MCAP file read back by the reference readers (Node.js: @mcap/core, @foxglove/rosmsg2-
# serialization; locked in mcap_check/package-lock.json, installed with `npm ci` at build time
# into the build tree). A short lockstep loop, domain 190, bus ports 47881/47882.
find_program(SELFMOTION_NPM npm)
set(_mcap_check ${CMAKE_CURRENT_BINARY_DIR}/mcap_check)
file(MAKE_DIRECTORY ${_mcap_check})
if(SELFMOTION_NPM)
  add_custom_command(
    OUTPUT ${_mcap_check}/node_modules/.package-lock.json
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/mcap_check/package.json
            ${CMAKE_CURRENT_SOURCE_DIR}/mcap_check/package-lock.json ${_mcap_check}/
    COMMAND ${SELFMOTION_NPM} ci --no-audit --no-fund --loglevel=error
    WORKING_DIRECTORY ${_mcap_check}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mcap_check/package.json ${CMAKE_CURRENT_SOURCE_DIR}/mcap_check/package-lock.json
    COMMENT "recorder_mcap_graph_test: npm ci (@mcap/core, @foxglove/rosmsg2-serialization)")
  add_custom_command(
    OUTPUT ${_mcap_check}/check.mjs
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/mcap_check/check.mjs ${_mcap_check}/check.mjs
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mcap_check/check.mjs)
  add_custom_target(recorder_mcap_check ALL
    DEPENDS ${_mcap_check}/node_modules/.package-lock.json ${_mcap_check}/check.mjs)
else()
  message(WARNING "recorder_mcap_graph_test will fail: npm not found (bash .ci/setup installs it)")
endif()
if(TARGET selfmotion_arm_simulator AND TARGET selfmotion_ppseco_test_gravity_compensation)
  add_test(NAME recorder_mcap_graph_test
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mcap_graph_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${_mcap_check})
  # A failure bound: 9 s idle, 45 s beside two CPU hogs and ctest -j2.
  set_tests_properties(recorder_mcap_graph_test PROPERTIES TIMEOUT 400)
endif()
