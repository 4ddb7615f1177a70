# Closed loop through the real bus at 1 kHz in real time: arm_simulator <-> ppseco_driver <->
# gravity compensation (holds for the first 500 states). The test sets ports, output_dirs and
# the duration.
graph: ppseco_sim_gravity_realtime
clock: realtime
nodes:
  sim:
    plugin: arm_simulator
    rate: 10
    params:
      urdf: ../../../../configs/robots/hit_arm.urdf
      geometry: none
      q0_deg: [10, 40, -20, -70, 30, 50, 0]
  driver:
    plugin: ppseco_driver
    rate: 1000
    params:
      urdf: ../../../../configs/robots/hit_arm.urdf
  controller:
    plugin: ppseco_test_gravity_compensation
    trigger: [joint_state]
    dispatch: inline
    params:
      urdf: ../../../../configs/robots/hit_arm.urdf
      hold_cycles: 500
  truth_recorder:
    plugin: recorder
    trigger: [joint_state]
    dispatch: thread
  state_recorder:
    plugin: recorder
    trigger: [joint_state]
    dispatch: thread
connections:
  - driver.joint_state -> controller.joint_state
  - controller.command -> driver.command
  - {from: sim.joint_state_truth, to: truth_recorder.joint_state, qos: {depth: 10000}}
  - {from: driver.joint_state, to: state_recorder.joint_state, qos: {depth: 10000}}
