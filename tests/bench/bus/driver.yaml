# The host side of the bus benchmark: ppseco_driver at 1 kHz with a gravity-compensation
# controller on its own thread (test fixture plugin), talking to sim.yaml's simulator.
# bench_bus sets the ports.
graph: bench_bus_driver
clock: realtime
nodes:
  driver:
    plugin: ppseco_driver
    rate: 1000
    params:
      urdf: ../../../configs/robots/hit_arm.urdf
  controller:
    plugin: ppseco_test_gravity_compensation
    trigger: [joint_state]
    dispatch: thread
    params:
      urdf: ../../../configs/robots/hit_arm.urdf
connections:
  - driver.joint_state -> controller.joint_state
  - controller.command -> driver.command
