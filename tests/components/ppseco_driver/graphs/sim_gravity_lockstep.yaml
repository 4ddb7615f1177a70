# Closed loop through the real bus, in lockstep: arm_simulator (MuJoCo, no model mismatch) <->
# ppseco_driver <-> gravity compensation from the project's own dynamics. The controller holds
# (joint-side position hold) for the first 500 cycles so the arm settles on its brakes' release,
# then sends tau = g(q) until it stops the graph at cycle 6000. Both the simulator's true joint
# states and the driver's joint states are recorded. The test sets the ports and output_dirs.
graph: ppseco_sim_gravity_lockstep
clock: lockstep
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
    trigger: [command]
    timeout_ms: 1000
    dispatch: thread
    params:
      urdf: ../../../../configs/robots/hit_arm.urdf
  controller:
    plugin: ppseco_test_gravity_compensation
    trigger: [joint_state]
    dispatch: thread
    params:
      urdf: ../../../../configs/robots/hit_arm.urdf
      hold_cycles: 500
      stop_after_cycles: 6000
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
