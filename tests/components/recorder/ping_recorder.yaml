# Recorder test graph: a 1 kHz JointState source recorded twice, every sample and every 10th. The
# first takes its queue every 7th step only (drain_every): still every sample, in order.
graph: ping_recorder
nodes:
  ping:
    plugin: ping
    rate: 1000
    params: {amplitude: 0.5, frequency_hz: 2.0}
  recorder:
    plugin: recorder
    trigger: [joint_state]
    dispatch: thread
    params: {output_dir: recordings/ping, drain_every: 7}
  recorder_every_10th:
    plugin: recorder
    trigger: [joint_state]
    dispatch: thread
    params: {output_dir: recordings/ping_10, decimation: 10}
connections:
  - {from: ping.out, to: recorder.joint_state, qos: {depth: 7000}}  # the whole run: a late step loses nothing
  - {from: ping.out, to: recorder_every_10th.joint_state, qos: {depth: 1000}}
