hosts:
  arm: {address: 198.51.100.1, peers: [perception, "198.51.100.9:7400"], multicast: maybe, domain: 300}
  perception: {address: 198.51.100.2, lease_ms: -1, security: {certificate: c.pem}}
security: {identity_ca: ca.pem, governance: [g]}
nodes:
  sink: {plugin: status_sink, host: arm, trigger: status, timeout_ms: 5, params: {threshold: 2}}
  ping: {plugin: ping, host: moon, rate: 0, realtime: {priority: 100, cpu: -1}}
connections:
  - {from: ping.out, to: sink.status, qos: {reliability: maybe, depth: 0, deadline_ms: 0, durability: x}}
  - ping.out -> sink.status
  - nodot -> sink.status
