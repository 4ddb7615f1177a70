# The layer rule (docs/ARCHITECTURE.md): no component, control-law plugin or app includes another
# unit's headers, reaches into its folder from CMake, or links its targets; the framework
# includes none of them. No build needed: both tests read source text with CMake alone.
# layer_check: the real tree. layer_check_fixtures: the same check must pass a tiny tree that
# keeps the rule and refuse each of nine copies of it with one violation added.
add_test(NAME layer_check
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)
add_test(NAME layer_check_fixtures
  COMMAND ${CMAKE_COMMAND} -DCHECKER=${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/fixtures -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers_fixtures.cmake)
set_tests_properties(layer_check layer_check_fixtures PROPERTIES TIMEOUT 60 LABELS layers)
