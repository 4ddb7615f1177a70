nodes:
  ping: {plugin: ping, rate: 10
