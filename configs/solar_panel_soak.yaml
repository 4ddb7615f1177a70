# The paper's experiment (configs/solar_panel.yaml) in real time on one host, its task looping
# forever: the workload of the 10-minute soak (docs/SOAK.md, tests/soak/soak.sh), which checks that
# memory stays flat, counts deadline misses and finds no error in the log.
#
# Real time as in configs/solar_panel_distributed_realtime.yaml: the driver clocks the bus at
# 1 kHz, the simulator's joints tick on their own clock, the controller steps on each joint state,
# the trajectory is periodic. The task: forth 6 s, 2 s at rest, back 6 s, 2 s at rest (16 s a
# loop, about 37 loops in 10 minutes).
include: solar_panel.yaml
graph: solar_panel_soak
clock: realtime
domain: 150
nodes:
  sim:
    rate: 10
    params: {local_port: 47900, peer_port: 47901}
  # A shared, non-real-time machine stalls for tens of ms: the joints' watchdog and the driver's
  # bounds ride that out (docs/components/ppseco_driver.md, Real time). The torque loop's three
  # nodes run at SCHED_FIFO, as on an arm's real-time box; the rest at normal priority.
  driver:
    rate: 1000
    realtime: {priority: 70}
    params:
      local_port: 47901
      peer_port: 47900
      watchdog_cycles: 50
      link_loss_cycles: 100
      max_state_age_cycles: 20
      command_timeout_cycles: 20
  controller:
    trigger: [joint_state]
    timeout_ms: 2
    realtime: {priority: 65}
  # A hold stops the task within 50 ms, so that the reference is where the arm stopped when the
  # inputs come back (a long ramp runs on while the joints hold, and the resume would jerk).
  trajectory:
    rate: 1000
    realtime: {priority: 60}
    params: {loop: true, loop_hold_s: 2.0, hold_ramp_s: 0.05}
  # Never done: the run ends at --duration (the cap only stops a forgotten run).
  task: {params: {max_duration_s: 86400.0, progress_period_s: 10.0}}
  # 10 minutes at 1 kHz of six streams would be gigabytes: every 100th sample (10 Hz).
  recorder: {params: {output_dir: recordings/solar_panel_soak, decimation: 100}}
