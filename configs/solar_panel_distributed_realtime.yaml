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
  driver: {rate: 1000}
  controller:
    trigger: [joint_state]
    timeout_ms: 2
  task: {params: {max_duration_s: 40.0}}
