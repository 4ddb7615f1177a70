# The out-of-tree plugin path, end to end: installs this build into a temporary prefix, builds
# the example law in damped_inverse_dynamics/ (its own project, find_package(selfmotion) only;
# not added to this build) and runs it. Needs the whole build installed: depends on the CLI,
# which depends on every plugin, and on the conformance suite it reuses.
selfmotion_add_test(out_of_tree_plugin_test SOURCES out_of_tree_test.cpp TIMEOUT 400 LABELS e2e)
add_dependencies(out_of_tree_plugin_test selfmotion_cli control_law_conformance_test)
target_compile_definitions(out_of_tree_plugin_test PRIVATE
  SELFMOTION_CMAKE_COMMAND="${CMAKE_COMMAND}"
  SELFMOTION_INSTALL_LIBDIR="${CMAKE_INSTALL_LIBDIR}"
  SELFMOTION_CONFORMANCE_TEST="$<TARGET_FILE:control_law_conformance_test>")

# The example of docs/PLUGINS.md (docs/examples/out_of_tree_law) built against this build
# installed into a temporary prefix, and its own tests run: the conformance suite of
# selfmotion::conformance on its law, selfmotion::testing's TestNode on its component. Needs the
# whole build installed (`ctest` after a full build). Compiles in -j2: run alone.
add_test(NAME install_example_test
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR}
          -DEXAMPLE_DIR=${PROJECT_SOURCE_DIR}/docs/examples/out_of_tree_law
          -DGENERATOR=${CMAKE_GENERATOR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/install_example.cmake)
set_tests_properties(install_example_test PROPERTIES TIMEOUT 300 LABELS e2e RUN_SERIAL TRUE)
