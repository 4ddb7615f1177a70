# Distributed runs over test hosts made of network namespaces (tests/distributed/netns.sh):
# need root, as in CI; without it the scripts report SKIP (exit 77). DDS domains 110-129.
add_executable(selfmotion_intruder intruder.cpp)
target_link_libraries(selfmotion_intruder PRIVATE selfmotion::runtime)
target_compile_options(selfmotion_intruder PRIVATE ${SELFMOTION_WARNINGS})

set(_dist_deps selfmotion_cli selfmotion_intruder)
set(_dist ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME distributed_experiment COMMAND bash ${_dist}/experiment_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
add_test(NAME distributed_fault_kill COMMAND bash ${_dist}/faults_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} kill)
add_test(NAME distributed_fault_cut COMMAND bash ${_dist}/faults_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} cut)
add_test(NAME distributed_security COMMAND bash ${_dist}/security_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
add_test(NAME distributed_bad_samples COMMAND bash ${_dist}/bad_samples_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(distributed_experiment distributed_fault_kill distributed_fault_cut distributed_security
                     distributed_bad_samples
                     PROPERTIES TIMEOUT 170 SKIP_RETURN_CODE 77 LABELS distributed RUN_SERIAL TRUE)
add_dependencies(selfmotion_intruder selfmotion_cli)

selfmotion_add_test(distributed_host_config_test SOURCES host_config_test.cpp LIBRARIES selfmotion::runtime TIMEOUT 60)

# The same faults in real time: they need a machine that keeps the 1 kHz loop (a scheduling
# stall beyond the joints' 50-cycle watchdog faults them), so they are opt-in.
option(SELFMOTION_REALTIME_FAULT_TESTS "register the real-time distributed fault tests" OFF)
if(SELFMOTION_REALTIME_FAULT_TESTS)
  add_test(NAME distributed_fault_kill_realtime
           COMMAND bash ${_dist}/faults_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} kill realtime)
  add_test(NAME distributed_fault_cut_realtime
           COMMAND bash ${_dist}/faults_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} cut realtime)
  set_tests_properties(distributed_fault_kill_realtime distributed_fault_cut_realtime
                       PROPERTIES TIMEOUT 170 SKIP_RETURN_CODE 77 LABELS distributed RUN_SERIAL TRUE)
endif()
