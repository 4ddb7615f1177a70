selfmotion_add_test(arm_simulator_physics_test SOURCES physics_test.cpp
  LIBRARIES selfmotion_arm_simulator_core selfmotion::arm TIMEOUT 120)
selfmotion_add_test(arm_simulator_bus_test SOURCES bus_test.cpp
  LIBRARIES selfmotion_arm_simulator_core selfmotion::arm TIMEOUT 120)
selfmotion_add_test(arm_simulator_truth_test SOURCES truth_test.cpp
  LIBRARIES selfmotion_arm_simulator_core TIMEOUT 120)
