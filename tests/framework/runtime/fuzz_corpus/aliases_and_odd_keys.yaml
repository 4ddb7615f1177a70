base: &b {plugin: ping, rate: 10, params: {amplitude: &v [1, *b]}}
nodes:
  a: *b
  b: {<<: *b, log_level: loud}
  ? [k]
  : {plugin: relay}
connections: [*v, {from: a.out}, 7]
