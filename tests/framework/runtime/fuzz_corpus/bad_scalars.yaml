nodes:
  "a.b": {plugin: ping}
  "": {plugin: ping}
  c:
    plugin: [ping]
    rate: .inf
    trigger: {a: b}
    dispatch: inline
    timeout_ms: nan
clock: sideways
domain: 1.5
lock_memory: perhaps
