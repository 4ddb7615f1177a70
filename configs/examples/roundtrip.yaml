# Round-trip latency of a 7-joint JointState through the framework, between two processes:
#   host a: ping (1 kHz) -> [DDS] -> host b: relay -> [DDS] -> host a: probe
# Used by tests/bench/runtime/roundtrip.sh against Cyclone's ddsperf ping/pong.
graph: roundtrip
hosts:
  a: {}
  b: {}
nodes:
  ping:
    plugin: ping
    host: a
    rate: 1000
  probe:
    plugin: latency_probe
    host: a
    trigger: [in]
    dispatch: inline
  relay:
    plugin: relay
    host: b
    trigger: [in]
    dispatch: inline
connections:
  - ping.out -> relay.in
  - relay.out -> probe.in
