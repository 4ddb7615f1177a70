# The paper's experiment (configs/solar_panel.yaml) split over three hosts, as it would run on
# the arm's real-time box, a perception box and a planning box (docs/DISTRIBUTED.md):
#
#   arm:        sim, driver, controller, trajectory, task, recorder  (the torque loop stays local)
#   perception: camera, fusion, monitor      (joint_state in, distance out, over the network)
#   planner:    the fallback planner (OMPL), which plans to the goal when the controller asks for a
#               fallback or an emergency lasts; its path goes to the trajectory and the controller
#               switches to joint_trajectory (as in configs/in_plane_obstacle.yaml)
#
# Each host runs `selfmotion run configs/solar_panel_distributed.yaml --host NAME`; the runtime
# writes every process's Cyclone configuration from hosts: (the host's address selects the
# interface, the other hosts' addresses are the unicast peers, multicast off). The addresses are
# TEST-NET-2 (198.51.100.0/24): the test hosts of tests/distributed, network namespaces.
#
# Time: lockstep across the bus. The simulator owns time and a cycle waits for the perception
# host's distance report of that cycle, so the closed loop gives the single-host result however
# slow the network; the controller's deadline QoS on its inputs is ignored in lockstep (it waits
# lockstep_wait_ms instead) and counted. solar_panel_distributed_realtime.yaml is the realtime
# variant where the deadlines act (the fault tests).
include: solar_panel.yaml
graph: solar_panel_distributed
hosts:
  arm: {address: 198.51.100.1, multicast: false, max_participants: 10, lease_ms: 1000}
  perception: {address: 198.51.100.2, multicast: false, max_participants: 10, lease_ms: 1000}
  planner: {address: 198.51.100.3, multicast: false, max_participants: 10, lease_ms: 1000}
nodes:
  sim: {host: arm}
  driver: {host: arm}
  # timeout_ms: the controller also steps when no input came, so that lockstep_wait_ms bounds
  # the wait for a lost host's report even when nothing else arrives; SCHED_FIFO so that a
  # loaded machine does not delay that step (a warning and normal priority without permission).
  controller:
    host: arm
    trigger: [joint_state, reference, distance]
    timeout_ms: 5
    realtime: {priority: 60}
    laws: {joint_trajectory: {kp: 2500, kd: 100}}
  trajectory: {host: arm}
  task: {host: arm}
  recorder: {host: arm, params: {output_dir: recordings/solar_panel_distributed}}
  camera: {host: perception}
  fusion: {host: perception}
  monitor: {host: perception}
  planner:
    plugin: fallback_planner
    host: planner
    trigger: [status]
    dispatch: thread
    params:
      time_budget_s: 2.0
      velocity_ratio: 0.3
      max_acceleration: 1.5
connections:
  # The controller's inputs with deadline and liveliness QoS: a lost host is seen in bounded time.
  - {from: driver.joint_state, to: controller.joint_state, qos: {deadline_ms: 5, liveliness_ms: 1000}}
  - {from: trajectory.reference, to: controller.reference, qos: {deadline_ms: 20, liveliness_ms: 1000}}
  - {from: monitor.distance, to: controller.distance, qos: {deadline_ms: 20, liveliness_ms: 1000}}
  # Deep enough that a plan or a map being read never drops the status that asks for a plan.
  - {from: controller.status, to: planner.status, qos: {depth: 2000}}
  # Lockstep: queues for the plan's duration of samples (docs/components/fallback_planner.md); the
  # path's history reaches a trajectory that matches the planner late (its first promise).
  - {from: driver.joint_state, to: planner.joint_state, qos: {depth: 2000}}
  - {from: fusion.map, to: planner.map, qos: {depth: 64}}
  - {from: planner.path, to: trajectory.joint_path, qos: {depth: 64, durability: transient_local}}
  # The task's goal (the trajectory's last waypoint), for the planner on its own host.
  - {from: trajectory.goal, to: planner.goal, qos: {depth: 1, durability: transient_local}}
