# The 10-minute real-time soak (docs/SOAK.md). Not part of the default run: it lasts ten minutes
# and its deadline misses depend on the machine. Opt in with -DSELFMOTION_SOAK_TEST=ON, then
# `ctest -L soak` (DDS domain 150, UDP ports 47900-47901).
option(SELFMOTION_SOAK_TEST "register the 10-minute real-time soak as a ctest test (label soak)" OFF)
if(SELFMOTION_SOAK_TEST)
  add_test(NAME soak COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/soak.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                                  ${CMAKE_BINARY_DIR}/soak)
  set_tests_properties(soak PROPERTIES TIMEOUT 720 LABELS soak RUN_SERIAL TRUE)
endif()
