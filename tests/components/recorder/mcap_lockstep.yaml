# The recorder's MCAP file on a short closed loop in lockstep (recorder_mcap_graph_test):
# arm_simulator <-> ppseco_driver <-> gravity compensation (the driver tests' fixture), which
# stops the graph at its stop_after_cycles. The recorder takes the joint states, the commands and
# the simulator's truth; its urdf comes from the robot section. The test sets mcap, the bus
# ports, the stop cycle and the output folder.
graph: recorder_mcap_lockstep
clock: lockstep
robot:
  urdf: ../../../configs/robots/hit_arm.urdf
  q0_deg: [10, 40, -20, -70, 30, 50, 0]
nodes:
  sim:
    plugin: arm_simulator
    rate: 10
    params: {geometry: none}
  driver:
    plugin: ppseco_driver
    trigger: [command]
    timeout_ms: 1000
    dispatch: thread
    params: {urdf: ../../../configs/robots/hit_arm.urdf}
  controller:
    plugin: ppseco_test_gravity_compensation
    trigger: [joint_state]
    dispatch: thread
    params:
      urdf: ../../../configs/robots/hit_arm.urdf
      hold_cycles: 200
      stop_after_cycles: 1500
  recorder:
    plugin: recorder
    trigger: [joint_state, command, truth]
    dispatch: thread
connections:
  - driver.joint_state -> controller.joint_state
  - controller.command -> driver.command
  - {from: driver.joint_state, to: recorder.joint_state, qos: {depth: 10000}}
  - {from: controller.command, to: recorder.command, qos: {depth: 10000}}
  - {from: sim.truth, to: recorder.truth, qos: {depth: 10000}}
