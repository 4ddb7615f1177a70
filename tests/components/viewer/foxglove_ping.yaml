# viewer_foxglove_test graph (real time): a 1 kHz JointState source into the viewer, whose
# Foxglove endpoint the test reads; the page on 47885, the Foxglove WebSocket on 47886.
graph: foxglove_ping
nodes:
  ping:
    plugin: ping
    rate: 1000
    params: {amplitude: 0.5, frequency_hz: 1.0}
  viewer:
    plugin: viewer
    rate: 30
    params: {urdf: ../../../configs/robots/hit_arm.urdf, port: 47885, foxglove_port: 47886}
connections:
  - {from: ping.out, to: viewer.joint_state}
