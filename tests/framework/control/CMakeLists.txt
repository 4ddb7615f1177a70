# ExtendedInverseDynamics against independent oracles: KDL's forward kinematics and dynamics
# (through tests/framework/arm's URDF converter), finite differences, an SVD pseudo-inverse and
# Rodrigues' formula.
selfmotion_add_test(test_extended_inverse_dynamics
  SOURCES test_extended_inverse_dynamics.cpp
  LIBRARIES selfmotion::control selfmotion_arm_kdl_oracle
  TIMEOUT 60)
target_include_directories(test_extended_inverse_dynamics PRIVATE ${PROJECT_SOURCE_DIR}/tests/framework/arm)
