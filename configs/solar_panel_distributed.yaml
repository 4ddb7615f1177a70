# The paper's experiment (configs/solar_panel.yaml) split over three hosts, as it would run on
# the arm's real-time box, a perception box and a planning box (docs/DISTRIBUTED.md):
#
#   arm:        sim, driver, controller, trajectory, task, recorder  (the torque loop stays local)
#   perception: camera, fusion, monitor      (joint_state in, distance out, over the network)
#   planner:    planner_probe, a latency_probe on the joint state until components/fallback_planner
#               takes this host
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
  # the wait for a lost host's report even when nothing else arrives.
  controller: {host: arm, trigger: [joint_state, reference, distance], timeout_ms: 5}
  trajectory: {host: arm}
  task: {host: arm}
  recorder: {host: arm, params: {output_dir: recordings/solar_panel_distributed}}
  camera: {host: perception}
  fusion: {host: perception}
  monitor: {host: perception}
  planner_probe:
    plugin: latency_probe
    host: planner
    trigger: [in]
    dispatch: inline
    params: {capacity: 100000}
connections:
  # The controller's inputs with deadline and liveliness QoS: a lost host is seen in bounded time.
  - {from: driver.joint_state, to: controller.joint_state, qos: {deadline_ms: 5, liveliness_ms: 1000}}
  - {from: trajectory.reference, to: controller.reference, qos: {deadline_ms: 20, liveliness_ms: 1000}}
  - {from: monitor.distance, to: controller.distance, qos: {deadline_ms: 20, liveliness_ms: 1000}}
  - driver.joint_state -> planner_probe.in
