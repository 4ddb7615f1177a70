# End-to-end test graph: the trajectory at 1 kHz, its reference recorded as CSV.
graph: trajectory_recorder
nodes:
  trajectory:
    plugin: trajectory
    rate: 1000
    params:
      start_hold_s: 0.3
      durations: [1.2]
      hold_ramp_s: 0.2
  recorder:
    plugin: recorder
    trigger: [reference]
    dispatch: thread
    params:
      output_dir: recordings/trajectory_recorder
connections:
  - {from: trajectory.reference, to: recorder.reference, qos: {depth: 1000}}
