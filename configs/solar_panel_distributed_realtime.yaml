# configs/solar_panel_distributed.yaml in real time: the driver clocks the bus at 1 kHz, the
# controller steps on each joint state (timeout_ms: the stale-input check still runs when no
# state comes) and the deadlines of its inputs act: a perception host that dies or is cut off
# stops the distance reports, and the controller holds within a cycle of their deadline
# (docs/DISTRIBUTED.md, tests/distributed/faults_test.sh). The trajectory holds with it and
# resumes when the reports come back.
include: solar_panel_distributed.yaml
graph: solar_panel_distributed_realtime
clock: realtime
nodes:
  sim: {rate: 10}
  # A shared, non-real-time machine stalls for tens of ms: the joints' watchdog and the
  # driver's bounds ride that out (docs/components/ppseco_driver.md, Real time).
  driver:
    rate: 1000
    params: {watchdog_cycles: 50, link_loss_cycles: 100, max_state_age_cycles: 20, command_timeout_cycles: 20}
  controller:
    trigger: [joint_state]
    timeout_ms: 2
  # A hold stops the task within 50 ms, so that the reference is where the arm stopped when
  # the inputs come back (a long ramp runs on while the joints hold, and the resume would jerk).
  trajectory: {rate: 1000, params: {hold_ramp_s: 0.05}}
  task: {params: {max_duration_s: 40.0}}
connections:
  # The perception host promises a distance report every 20 ms. Joint state and reference come
  # from this host, where the driver's own K = 20 cycles already guard the torque loop: their
  # 100 ms only catch a dead process, not the scheduling stalls of a shared machine.
  - {from: driver.joint_state, to: controller.joint_state, qos: {deadline_ms: 100, liveliness_ms: 1000}}
  - {from: trajectory.reference, to: controller.reference, qos: {deadline_ms: 100, liveliness_ms: 1000}}
  - {from: monitor.distance, to: controller.distance, qos: {deadline_ms: 20, liveliness_ms: 1000}}
