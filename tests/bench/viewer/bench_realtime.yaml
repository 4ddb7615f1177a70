# bench_viewer's graph as deployed: bench.yaml (the paper's experiment, its controller timed) on
# the real-time clock, as configs/solar_panel_soak.yaml runs it on one host. The driver clocks the
# bus at 1 kHz, the controller steps on each joint state, the trajectory is periodic. As on an
# arm's real-time box, the torque loop's three nodes run at SCHED_FIFO on a CPU of their own
# (CPU 1), the rest (the viewer among them) at normal priority. The viewer's 30 Hz is then 30 Hz
# of wall-clock time, and a control step has the rest of its millisecond to itself.
include: bench.yaml
graph: bench_viewer_realtime
clock: realtime
nodes:
  # The simulated joints stand for hardware, whose answers no load on the host delays: their bus
  # thread at SCHED_FIFO too, on the other CPU.
  sim: {rate: 10, realtime: {priority: 75, cpu: 0}}
  # A shared, non-real-time machine stalls for tens of ms: the bounds of solar_panel_soak.yaml.
  driver:
    rate: 1000
    realtime: {priority: 70, cpu: 1}
    params: {watchdog_cycles: 50, link_loss_cycles: 100, max_state_age_cycles: 20, command_timeout_cycles: 20}
  controller:
    trigger: [joint_state]
    timeout_ms: 2
    realtime: {priority: 65, cpu: 1}
  trajectory:
    rate: 1000
    realtime: {priority: 60, cpu: 1}
    params: {hold_ramp_s: 0.05}
  task: {params: {max_duration_s: 40.0}}
