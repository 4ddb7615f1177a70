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
