# bench_perception_realtime's graph: the paper's experiment from the map alone
# (configs/solar_panel_map_only.yaml: two 160 x 120 depth cameras, fusion at 5 mm, the monitor on
# the map), on the real-time clock, the cameras at 30 Hz. As on an arm's real-time box (and as
# tests/bench/viewer/bench_realtime.yaml runs the torque loop): the driver, controller and
# trajectory at SCHED_FIFO on CPU 1, the simulated joints' bus thread at SCHED_FIFO on CPU 0;
# perception (cameras, fusion, the monitor's map thread) at normal priority wherever it fits.
# The controller's own step stays on the joint state's thread; the monitor runs inline on the
# delivering thread. bench_perception_realtime sets the ports, and runs the graph once as it is
# and once without perception (--set camera.rate_hz=0.01: one scan at the start, none after;
# --set known.fixtures=...: the panel declared as a fixture). The robot:, world: and known:
# sections of the included graph keep naming their files.
include: ../../../configs/solar_panel_map_only.yaml
graph: bench_perception_realtime
clock: realtime
nodes:
  sim:
    rate: 10
    realtime: {priority: 75, cpu: 0}
  # A shared, non-real-time machine stalls for tens of ms: the bounds of solar_panel_soak.yaml.
  driver:
    rate: 1000
    realtime: {priority: 70, cpu: 1}
    params:
      watchdog_cycles: 50
      link_loss_cycles: 100
      max_state_age_cycles: 20
      command_timeout_cycles: 20
  camera:
    params:
      rate_hz: 30
  # Ray casting clears some 340k voxels a cloud at 5 mm (about 40 ms): 25 clouds a second, fewer
  # than the cameras' 60. Seen-through clearing alone keeps up (docs/PERCEPTION.md, "Real time").
  fusion:
    params: {seen_through_bin_mrad: 10, cast_rays: false}
  trajectory:
    rate: 1000
    realtime: {priority: 60, cpu: 1}
    params: {hold_ramp_s: 0.05}
  controller:
    trigger: [joint_state]
    timeout_ms: 2
    realtime: {priority: 65, cpu: 1}
  task:
    params: {settle_s: 0.5, max_duration_s: 40.0}
