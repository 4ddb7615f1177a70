# One suite every control law must pass, loaded by name through the real plugin loader.
selfmotion_add_test(control_law_conformance_test
  SOURCES conformance_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/lock_counter.cpp
          ${PROJECT_SOURCE_DIR}/tests/support/malloc_counter.c
  LIBRARIES selfmotion::control ${CMAKE_DL_LIBS})
target_include_directories(control_law_conformance_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_dependencies(control_law_conformance_test selfmotion_plugins)
