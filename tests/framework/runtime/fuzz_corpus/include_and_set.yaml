include: inc.yaml
nodes:
  ping:
    rate: 20
    params: {amplitude: 2}
#%inc.yaml
nodes:
  ping:
    plugin: ping
    rate: 10
  relay: {plugin: relay, trigger: [in], dispatch: inline}
connections:
  - ping.out -> relay.in
  - relay.out -> ping.echo
#%set
ping.amplitude=0.5
relay.x=[1, 2
ghost.a=1
