# The paper's task (configs/solar_panel.yaml) where self-motion alone cannot finish it: a post
# (scenes/in_plane_obstacle.yaml) closes the elbow's way out between it and the panel. The
# controller reports "fallback requested" (d < d_safe, no leverage, d not growing), the
# trajectory holds, and the fallback planner plans with OMPL from the measured joint state to a
# configuration of the task's goal pose (the trajectory's goal output) chosen along its self-motion family by clearance. The
# trajectory follows the path, the controller hands over to joint_trajectory while it moves and
# back to nullspace_avoidance at its end; the path ends at the goal, so the task is then done
# (trajectory joint_path_end: finish) and settles there.
#
#   controller --status--> planner <--joint_state-- driver,  fusion --map--> planner
#   planner --path--> trajectory --joint_reference--> controller (path_law: joint_trajectory)
#
# Without the planner (configs/in_plane_obstacle_no_fallback.yaml, or --set planner.enabled=false)
# the task holds where it stalled: the summary says stalled: true.
include: solar_panel.yaml
graph: in_plane_obstacle
world:
  scene: scenes/in_plane_obstacle.yaml
# The cell declares both fixtures, the panel and the post (a file of its own).
known:
  fixtures: known/in_plane_obstacle.yaml
nodes:
  sim:
    params:
      local_port: 47502
      peer_port: 47501
  driver:
    params:
      local_port: 47501
      peer_port: 47502
  trajectory:
    params:
      hold_on_fallback_request: true
      joint_path_end: finish
  controller:
    params:
      path_law: joint_trajectory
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
      joint_trajectory:
        kp: 2500
        kd: 100
  planner:
    plugin: fallback_planner
    trigger: [status]
    dispatch: thread
    params:
      planner: RRTConnect
      time_budget_s: 2.0
      margin: 0.02
      velocity_ratio: 0.3
      max_acceleration: 1.5
  task:
    params:
      max_duration_s: 30.0
  recorder:
    params:
      output_dir: recordings/in_plane_obstacle
connections:
  # Deep enough that a plan or a map being read never drops the status that asks for a plan.
  - {from: controller.status, to: planner.status, qos: {depth: 2000}}
  # Lockstep: the planner takes the joint state of each status's cycle and the maps up to its
  # time less the map latency, and the trajectory every path and promise (docs/components/
  # fallback_planner.md): the queues hold the plan's duration (500 ms) of them and more, and the
  # path's history reaches a trajectory that matches the planner late (its first promise).
  - {from: driver.joint_state, to: planner.joint_state, qos: {depth: 2000}}
  - {from: fusion.map, to: planner.map, qos: {depth: 64}}
  - {from: planner.path, to: trajectory.joint_path, qos: {depth: 64, durability: transient_local}}
  # The task's goal, declared once by the trajectory's waypoints; the planner plans to it.
  - {from: trajectory.goal, to: planner.goal, qos: {depth: 1, durability: transient_local}}
  - trajectory.joint_reference -> controller.joint_reference
