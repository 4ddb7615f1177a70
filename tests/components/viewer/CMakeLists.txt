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
