# The smallest useful graph: a periodic source and a relay that echoes its samples back.
# Messages flow both ways; ping measures their round trip. Split over two processes with
#   selfmotion run configs/examples/ping_relay.yaml --host a   (and --host b in another shell)
graph: ping_relay
hosts:
  a: {}
  b: {}
nodes:
  ping:
    plugin: ping
    host: a
    rate: 1000
    params:
      amplitude: 0.5
      frequency_hz: 1.0
  relay:
    plugin: relay
    host: b
    trigger: [in]
    dispatch: inline
connections:
  - ping.out -> relay.in
  - relay.out -> ping.echo
