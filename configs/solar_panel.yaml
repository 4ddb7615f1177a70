# The paper's experiment (Jiang et al. 2013, section 4; AVOIDANCE.md section 7), in lockstep
# simulation: the tool pulls a solar panel from (0.2, 0, -0.5) to (0, 0, -0.5) m in 6 s after a
# 2 s hold, while the elbow swings away from the fixed panel by self-motion.
#
#   arm_simulator (MuJoCo) --PPSeCo/UDP--> driver --joint_state--> controller --command--> driver
#   depth camera --points--> octomap_fusion --map--> distance_monitor --distance--> controller
#   (the monitor also measures the panel exactly: a fixture the deployment declares under known:)
#   trajectory --reference--> controller --status--> trajectory (holds in emergencies), task, recorder
#
# Plant: 5 % more mass and inertia than the controller's model, joint friction 0.5 N m s/rad
# viscous and 0.3 N m Coulomb. Inner loop: PID at omega = 50 rad/s (K_P = 3 omega^2,
# K_D = 3 omega, K_I = omega^3): against this plant a PD loop leaves millimetres (AVOIDANCE.md 6).
# The null space follows the paper's eq. 21 (K_N = 0) unless a run sets K_N.
graph: solar_panel
clock: lockstep
domain: 0
# The arm, for every node that needs it (a node may still set its own urdf:, geometry:, q0_deg:).
robot:
  urdf: robots/hit_arm.urdf
  geometry: robots/hit_arm.geometry.yaml
  q0_deg: [100.8, 34.0, -59.8, -125.7, -30.0, 104.8, -54.3]
# The simulated world: read by the simulator and the simulated camera only. The control side
# sees it through the camera's map, and through the fixtures below.
world:
  scene: scenes/solar_panel.yaml
# What the deployment declares in advance, as a cell's CAD would give it: the fixed panel, in a
# file of its own. The monitor measures it exactly and drops its voxels from the map; with the
# map alone the elbow hides the panel's nearest part from the camera (docs/PERCEPTION.md).
known:
  fixtures: known/solar_panel.yaml
nodes:
  sim:
    plugin: arm_simulator
    # Drives only a supervising step (the bus has its own thread): 1 Hz, so a loaded machine's
    # stalls do not count as deadline misses of a lockstep run.
    rate: 1
    params:
      mass_scale: 1.05
      inertia_scale: 1.05
      viscous_friction: 0.5
      coulomb_friction: 0.3
      local_port: 47302
      peer_port: 47301
  driver:
    plugin: ppseco_driver
    trigger: [command]
    timeout_ms: 1000
    params:
      local_port: 47301
      peer_port: 47302
  camera:
    plugin: depth_sensor
    trigger: [joint_state]
    params:
      position: [0.45, -0.55, 0.05]
      look_at: [-0.12, 0.22, -0.30]
      width: 160
      height: 120
      fov_deg: 60
      rate_hz: 10
  fusion:
    plugin: octomap_fusion
    trigger: [cloud]
    params:
      resolution: 0.005
      self_filter_padding: 0.02
  monitor:
    plugin: distance_monitor
    trigger: [joint_state]
    dispatch: inline
    params:
      d_max: 0.2
  trajectory:
    plugin: trajectory
    trigger: [joint_state]
    dispatch: inline
    params:
      waypoints: [0.2, 0.0, -0.5, 0.0, 0.0, -0.5]
      durations: [6.0]
      orientation_wxyz: [0.0, 1.0, 0.0, 0.0]
      start_hold_s: 2.0
      # With the robot's urdf (robot:), a pre-flight against the arm (docs/PREFLIGHT.md): waypoints
      # in reach, the task starting at the measured tool, every segment within the joints'
      # velocity and acceleration limits.
  controller:
    plugin: controller
    trigger: [joint_state, reference, distance]
    params:
      law: nullspace_avoidance
    laws:
      nullspace_avoidance:
        K: 6.0
        d_safe: 0.05
        d_lim: 0.01
        M_N: 0.02
        D_N: 1.0
        K_N: 0.0
        kp_position: 7500
        kd_position: 150
        ki_position: 125000
        kp_orientation: 7500
        kd_orientation: 150
        ki_orientation: 125000
      inverse_dynamics:
        kp_position: 7500
        kd_position: 150
        ki_position: 125000
        kp_orientation: 7500
        kd_orientation: 150
        ki_orientation: 125000
  # Judges the task from the measured tool (docs/components/task_monitor.md): done once the tool
  # is within 1 mm and 0.01 rad of the final pose and at rest (1 mm/s, 0.1 rad/s) for 4 s.
  task:
    plugin: task_monitor
    trigger: [status]
    params:
      settle_s: 4.0
      max_duration_s: 20.0
  recorder:
    plugin: recorder
    trigger: [status, truth, distance, joint_state, reference, command]
    params:
      output_dir: recordings/solar_panel
      decimation: 1
connections:
  - driver.joint_state -> controller.joint_state
  - driver.joint_state -> monitor.joint_state
  - driver.joint_state -> trajectory.joint_state
  - {from: driver.joint_state, to: camera.joint_state, qos: {depth: 2000}}
  - {from: driver.joint_state, to: fusion.joint_state, qos: {depth: 2000}}
  - controller.command -> driver.command
  # Lockstep: the loop runs at most the monitor's map_latency_ms (100 ms, a frame) ahead of the
  # cameras, so a few clouds wait at most; the depth keeps every one (fusion counts lost ones).
  - {from: camera.points, to: fusion.cloud, qos: {depth: 16}}
  - fusion.map -> monitor.map
  - monitor.distance -> controller.distance
  - trajectory.reference -> controller.reference
  - controller.status -> trajectory.status
  - {from: controller.status, to: task.status, qos: {depth: 2000}}
  - {from: trajectory.reference, to: task.reference, qos: {depth: 2000}}
  - {from: driver.joint_state, to: task.joint_state, qos: {depth: 2000}}
  - {from: sim.truth, to: task.truth, qos: {depth: 2000}}
  - {from: controller.status, to: recorder.status, qos: {depth: 2000}}
  - {from: sim.truth, to: recorder.truth, qos: {depth: 2000}}
  - {from: monitor.distance, to: recorder.distance, qos: {depth: 2000}}
  - {from: driver.joint_state, to: recorder.joint_state, qos: {depth: 2000}}
  - {from: trajectory.reference, to: recorder.reference, qos: {depth: 2000}}
  - {from: controller.command, to: recorder.command, qos: {depth: 2000}}
