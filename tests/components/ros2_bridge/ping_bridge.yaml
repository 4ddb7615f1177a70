# ros2_bridge test graph (real time): a 1 kHz JointState source into the bridge, for the goal
# test; the bridge's URDF is the project's arm.
graph: ping_bridge
nodes:
  ping:
    plugin: ping
    rate: 1000
    params: {amplitude: 0.5, frequency_hz: 1.0}
  bridge:
    plugin: ros2_bridge
    trigger: [joint_state]
    dispatch: thread
    timeout_ms: 100
    params: {urdf: ../../../configs/robots/hit_arm.urdf, rate_hz: 50}
connections:
  - {from: ping.out, to: bridge.joint_state, qos: {depth: 100}}
