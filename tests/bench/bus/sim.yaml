# The joint side of the bus benchmark: the arm simulator alone, keeping its own 1 kHz clock.
# bench_bus sets the robot description and the ports.
graph: bench_bus_sim
clock: realtime
nodes:
  sim:
    plugin: arm_simulator
    rate: 10
    params:
      geometry: none
      q0_deg: [10, 40, -20, -70, 30, 50, 0]
