# selfmotion::testing itself (DDS domain 195): the TestContext with a component of the test's
# own, and a law of the build hosted through it.
selfmotion_add_test(testing_context_test SOURCES test_context_test.cpp LIBRARIES selfmotion::testing TIMEOUT 60)
add_dependencies(testing_context_test selfmotion_inverse_dynamics)
