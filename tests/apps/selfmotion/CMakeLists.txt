# End-to-end runs of the CLI on the project's own graphs. The limit is a failure bound: about
# 380 s on the idle 2-core CI machine, over 900 s beside two CPU hogs and ctest -j2 (the
# solar panel's runs alone took 640 s there).
selfmotion_add_test(experiment_test SOURCES experiment_test.cpp TIMEOUT 2700 LABELS e2e)
target_include_directories(experiment_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_dependencies(experiment_test selfmotion_cli)

selfmotion_add_test(law_switch_test SOURCES law_switch_test.cpp TIMEOUT 300 LABELS e2e)
target_include_directories(law_switch_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_dependencies(law_switch_test selfmotion_cli)

# Every command with bad arguments and bad files: exit codes and messages (fast; no run goes
# past configure).
selfmotion_add_test(cli_errors_test SOURCES cli_errors_test.cpp TIMEOUT 300)
add_dependencies(cli_errors_test selfmotion_cli)

# The experiment's verdicts: failed runs (exit status, outcome, fault) and expectations.
selfmotion_add_test(experiment_spec_test
  SOURCES experiment_spec_test.cpp ${PROJECT_SOURCE_DIR}/apps/selfmotion/experiment_spec.cpp
  LIBRARIES selfmotion::runtime selfmotion::geometry selfmotion::scene)
# It validates a shipped graph, so it needs the plugins built.
add_dependencies(experiment_spec_test selfmotion_plugins)

# The outcome of a run: the decision itself, and runs of the CLI that end each way.
selfmotion_add_test(outcome_test SOURCES outcome_test.cpp ${PROJECT_SOURCE_DIR}/apps/selfmotion/outcome.cpp
                    LIBRARIES selfmotion::runtime TIMEOUT 30)
target_include_directories(outcome_test PRIVATE ${PROJECT_SOURCE_DIR}/apps/selfmotion)
selfmotion_add_test(run_outcome_test SOURCES run_outcome_test.cpp TIMEOUT 600 LABELS e2e)
add_dependencies(run_outcome_test selfmotion_cli)

# Lockstep covers perception: the map-only graph repeats beside two busy cores.
selfmotion_add_test(lockstep_repeat_test SOURCES lockstep_repeat_test.cpp TIMEOUT 900 LABELS e2e)
add_dependencies(lockstep_repeat_test selfmotion_cli selfmotion_plugins)

# Scene studies: the drawing, the scene files and the verdicts without a run (fast), and a
# six-scene study end to end with --jobs 2 (docs/BENCHMARK.md).
selfmotion_add_test(scene_study_test
  SOURCES scene_study_test.cpp ${PROJECT_SOURCE_DIR}/apps/selfmotion/scene_study.cpp
  LIBRARIES selfmotion::runtime selfmotion::arm selfmotion::geometry selfmotion::scene selfmotion::recording TIMEOUT 120)
target_include_directories(scene_study_test PRIVATE ${PROJECT_SOURCE_DIR}/apps/selfmotion)
# A failure bound: about 95 s idle, 394 s beside two CPU hogs and ctest -j2.
selfmotion_add_test(study_test SOURCES study_test.cpp TIMEOUT 1800 LABELS e2e)
target_include_directories(study_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_dependencies(study_test selfmotion_cli selfmotion_plugins)
