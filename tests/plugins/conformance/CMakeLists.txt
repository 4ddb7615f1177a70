# One suite every control law must pass (selfmotion::conformance), run on the built-in laws.
selfmotion_add_test(control_law_conformance_test
  SOURCES conformance_test.cpp
  LIBRARIES selfmotion::conformance)
add_dependencies(control_law_conformance_test selfmotion_plugins)
