# The benchmark's baseline (docs/BENCHMARK.md): the paper's arm, plant and task as in
# solar_panel.yaml, with the inverse-dynamics law that holds the arm angle and no perception
# at all: it only has to show whether the unaided elbow collides (a hard scene) or not (easy).
# Collisions are the simulator's ground truth (the task monitor's `collided`). Its recorder keeps
# the joint states at 100 Hz: on the base scene this run is the study's reference path.
graph: benchmark_baseline
clock: lockstep
domain: 0
robot:
  urdf: robots/hit_arm.urdf
  geometry: robots/hit_arm.geometry.yaml
  q0_deg: [100.8, 34.0, -59.8, -125.7, -30.0, 104.8, -54.3]
world:
  scene: scenes/empty.yaml
nodes:
  sim:
    plugin: arm_simulator
    rate: 1
    params:
      mass_scale: 1.05
      inertia_scale: 1.05
      viscous_friction: 0.5
      coulomb_friction: 0.3
      # The bus in the process, on the driver's thread (as benchmark_arm_angle.yaml).
      transport: in_process
  driver:
    plugin: ppseco_driver
    trigger: [command]
    timeout_ms: 1000
    params:
      transport: in_process
  trajectory:
    plugin: trajectory
    trigger: [joint_state]
    dispatch: inline
    params:
      waypoints: [0.2, 0.0, -0.5, 0.0, 0.0, -0.5]
      durations: [6.0]
      orientation_wxyz: [0.0, 1.0, 0.0, 0.0]
      start_hold_s: 2.0
  # One host in lockstep: the controller, the task monitor and the recorder step on the thread
  # that delivers their inputs (the driver's, mostly) instead of waking threads of their own: four
  # thread hand-offs a cycle fewer, the same numbers (docs/BENCHMARK.md, "Speed"). An input that
  # never comes still ends the run: the driver's timeout_ms.
  controller:
    plugin: controller
    trigger: [joint_state, reference]
    dispatch: inline
    params:
      law: inverse_dynamics
    laws:
      inverse_dynamics:
        kp_position: 7500
        kd_position: 150
        ki_position: 125000
        kp_orientation: 7500
        kd_orientation: 150
        ki_orientation: 125000
  task:
    plugin: task_monitor
    trigger: [status]
    dispatch: inline
    params:
      settle_s: 4.0
      max_duration_s: 20.0
  recorder:
    plugin: recorder
    trigger: [joint_state]
    dispatch: inline
    params:
      output_dir: recordings/benchmark_baseline
      decimation: 10
connections:
  - driver.joint_state -> controller.joint_state
  - driver.joint_state -> trajectory.joint_state
  - controller.command -> driver.command
  - trajectory.reference -> controller.reference
  - controller.status -> trajectory.status
  - {from: controller.status, to: task.status, qos: {depth: 2000}}
  - {from: trajectory.reference, to: task.reference, qos: {depth: 2000}}
  - {from: driver.joint_state, to: task.joint_state, qos: {depth: 2000}}
  - {from: sim.truth, to: task.truth, qos: {depth: 2000}}
  - {from: driver.joint_state, to: recorder.joint_state, qos: {depth: 2000}}
