# The peer law through the loader, against the inverse_dynamics plugin, KDL's dynamics and
# kinematics (tests/framework/arm's URDF converter), the geometry library and the graph validator.
selfmotion_add_test(gradient_projection_test
  SOURCES gradient_projection_test.cpp
  LIBRARIES selfmotion::control selfmotion::geometry selfmotion_arm_kdl_oracle
  TIMEOUT 120)
target_include_directories(gradient_projection_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/framework/arm
                                                    ${PROJECT_SOURCE_DIR}/plugins/gradient_projection)
add_dependencies(gradient_projection_test selfmotion_plugins)
