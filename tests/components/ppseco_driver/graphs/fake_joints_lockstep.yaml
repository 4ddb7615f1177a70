# The driver in lockstep against the test's FakeJoints: one bus cycle per controller answer.
# The controller stops the graph once it has answered state cycle 1500.
graph: ppseco_fake_joints_lockstep
clock: lockstep
nodes:
  driver:
    plugin: ppseco_driver
    trigger: [command]
    timeout_ms: 500
    dispatch: thread
    params:
      urdf: ../../../../configs/robots/hit_arm.urdf
  controller:
    plugin: ppseco_test_linear_torque
    trigger: [joint_state]
    dispatch: thread
    params:
      stop_after_cycles: 1500
connections:
  - driver.joint_state -> controller.joint_state
  - controller.command -> driver.command
