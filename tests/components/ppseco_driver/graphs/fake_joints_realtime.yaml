# The driver at 1 kHz against the test's FakeJoints, answered by a test controller whose torques
# name the state they were computed from. The test sets driver.local_port and driver.peer_port.
graph: ppseco_fake_joints_realtime
clock: realtime
nodes:
  driver:
    plugin: ppseco_driver
    rate: 1000
    params:
      urdf: ../../../../configs/robots/hit_arm.urdf
  controller:
    plugin: ppseco_test_linear_torque
    trigger: [joint_state]
    dispatch: inline
connections:
  - driver.joint_state -> controller.joint_state
  - controller.command -> driver.command
