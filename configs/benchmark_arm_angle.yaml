# The benchmark's arm-angle run (docs/BENCHMARK.md): the paper's graph from sensors only
# (solar_panel_map_only.yaml: two depth cameras, nothing known in advance), set up for worlds
# that change: the cameras at 30 Hz with rays without a return free up to 1.5 m, fusion clearing
# what the scans see through (no ray casting, which keeps up at 30 Hz: docs/PERCEPTION.md,
# "Real time"), the monitor's map latency one frame (34 ms), and the law's two options for
# moving obstacles. The study sets the scene of the simulator and of the cameras; the
# controller sees only the map.
include: solar_panel_map_only.yaml
graph: benchmark_arm_angle
nodes:
  # The bus without its socket: the driver hands each PPSeCo frame to the simulator in the same
  # process, on its own thread (docs/PPSECO.md, "Transports"): the same frames and the same
  # numbers as over UDP, two thread hand-offs a cycle fewer.
  sim:
    params:
      transport: in_process
  driver:
    params:
      transport: in_process
  camera:
    params:
      rate_hz: 30
      clear_range: 1.5
  # Fusion sends the voxels that changed (a full map every hundredth: each costs an encoding and
  # a decoding of the whole tree): most scans of a still world change nothing, and the monitor's
  # map is the same voxel for voxel. Changes must not be lost: the map connection below keeps
  # every one.
  fusion:
    params:
      cast_rays: false
      seen_through_bin_mrad: 10.0
      incremental: true
      full_every: 100
  monitor:
    params:
      map_latency_ms: 34
  # One host in lockstep: the controller, the task monitor and the recorder step on the thread
  # that delivers their inputs (the driver's, mostly) instead of waking threads of their own: four
  # thread hand-offs a cycle fewer, the same numbers (docs/BENCHMARK.md, "Speed"). An input that
  # never comes still ends the run: the driver's timeout_ms.
  task:
    dispatch: inline
  # The law's two options for moving obstacles (docs/CONTROL_LAWS.md, deviations): repel on the
  # distance the nearest obstacle will have closed in 200 ms, and speed the self-motion up by no
  # more than 15 rad/s^2 at any joint. Off by default: see there why.
  controller:
    dispatch: inline
    laws:
      nullspace_avoidance:
        approach_lead_ms: 200
        max_joint_acceleration_ratio: 1.5
  # The recorder drains its six queues once every ten cycles, on the cycle's last sample (the
  # command), instead of on each of the six every cycle: the same rows, some 7 takes a cycle
  # instead of some 40 (its connections keep 2000 samples).
  recorder:
    trigger: [command]
    dispatch: inline
    params:
      output_dir: recordings/benchmark_arm_angle
      decimation: 10
      drain_every: 10
connections:
  - {from: fusion.map, to: monitor.map, qos: {depth: 50}}
