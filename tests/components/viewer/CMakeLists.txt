# The viewer: its core pieces (recording reader, voxel changes, WebSocket server on port 47802),
# and end to end in headless Chromium (the experiment with --view on 47800, replay on 47801,
# UDP 47820/47821, DDS domain 140).
if(NOT TARGET selfmotion_viewer)
  return()
endif()

selfmotion_add_test(viewer_core_test SOURCES viewer_core_test.cpp
  ${PROJECT_SOURCE_DIR}/components/recorder/mcap_recording.cpp
  LIBRARIES selfmotion_viewer_core TIMEOUT 60)
# The recorder's MCAP recording, for a recording.mcap to replay (its IDL text header is generated).
target_include_directories(viewer_core_test PRIVATE ${PROJECT_SOURCE_DIR}/components/recorder
  ${PROJECT_BINARY_DIR}/components/recorder/generated)

# The Foxglove endpoint's step side allocates nothing (TCP 47884).
selfmotion_add_test(viewer_foxglove_core_test SOURCES foxglove_core_test.cpp
  ${PROJECT_SOURCE_DIR}/tests/support/malloc_counter.c LIBRARIES selfmotion_viewer_core TIMEOUT 60)

# --view wires what the system knows: the arm from the driver's joint state, not the
# simulator's ground truth (both publish JointState in the experiment's graph).
add_test(NAME viewer_feeds COMMAND ${CMAKE_BINARY_DIR}/bin/selfmotion graph ${PROJECT_SOURCE_DIR}/configs/solar_panel.yaml --view)
set_tests_properties(viewer_feeds PROPERTIES PASS_REGULAR_EXPRESSION
  "\"driver\" -> \"viewer\" \\[label=\"joint_state -> joint_state" FAIL_REGULAR_EXPRESSION "\"sim\" -> \"viewer\"")

find_program(SELFMOTION_NODE node)
if(SELFMOTION_NODE AND EXISTS /usr/bin/chromium)
  set(_out ${CMAKE_CURRENT_BINARY_DIR}/e2e)
  file(MAKE_DIRECTORY ${_out})
  add_test(NAME viewer_e2e COMMAND ${SELFMOTION_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/viewer_e2e.mjs)
  set_tests_properties(viewer_e2e PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE ENVIRONMENT
    "SELFMOTION_CLI=${CMAKE_BINARY_DIR}/bin/selfmotion;SELFMOTION_SOURCE_DIR=${PROJECT_SOURCE_DIR};VIEWER_NODE_MODULES=${VIEWER_NODE_MODULES};OUT_DIR=${_out};SELFMOTION_DOMAIN=140")
else()
  message(WARNING "viewer_e2e: not registered (needs node and /usr/bin/chromium: bash .ci/setup)")
endif()

# The Foxglove WebSocket endpoint read by the reference client (Node.js: @foxglove/ws-protocol
# over ws, @foxglove/rosmsg2-serialization; locked in foxglove_check/package-lock.json, installed
# with `npm ci` at build time into the build tree): foxglove_ping.yaml, a real-time graph, the
# page on TCP 47885, the endpoint on TCP 47886, DDS domain 191.
set(_foxglove_check ${CMAKE_CURRENT_BINARY_DIR}/foxglove_check)
file(MAKE_DIRECTORY ${_foxglove_check})
add_custom_command(
  OUTPUT ${_foxglove_check}/node_modules/.package-lock.json
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/foxglove_check/package.json
          ${CMAKE_CURRENT_SOURCE_DIR}/foxglove_check/package-lock.json ${_foxglove_check}/
  COMMAND ${SELFMOTION_NPM} ci --no-audit --no-fund --loglevel=error
  WORKING_DIRECTORY ${_foxglove_check}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/foxglove_check/package.json ${CMAKE_CURRENT_SOURCE_DIR}/foxglove_check/package-lock.json
  COMMENT "viewer_foxglove_test: npm ci (@foxglove/ws-protocol, ws, @foxglove/rosmsg2-serialization)")
add_custom_command(
  OUTPUT ${_foxglove_check}/check.mjs
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/foxglove_check/check.mjs ${_foxglove_check}/check.mjs
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/foxglove_check/check.mjs)
add_custom_target(viewer_foxglove_check ALL
  DEPENDS ${_foxglove_check}/node_modules/.package-lock.json ${_foxglove_check}/check.mjs)
if(SELFMOTION_NODE AND TARGET selfmotion_ping)
  add_test(NAME viewer_foxglove_test
    COMMAND ${SELFMOTION_NODE} ${_foxglove_check}/check.mjs ${CMAKE_BINARY_DIR}/bin/selfmotion
            ${CMAKE_CURRENT_SOURCE_DIR}/foxglove_ping.yaml ${_foxglove_check} 47886)
  set_tests_properties(viewer_foxglove_test PROPERTIES TIMEOUT 200 ENVIRONMENT "SELFMOTION_DOMAIN=191")
else()
  message(WARNING "viewer_foxglove_test: not registered (needs node: bash .ci/setup)")
endif()
