# The paper's experiment (solar_panel.yaml) with its state on the wire for ROS 2: the ros2_bridge
# publishes rt/joint_states, rt/tf, rt/clock and rt/selfmotion/status as a ROS 2 node with
# rmw_cyclonedds_cpp would, and takes a tool goal from rt/selfmotion/goal
# (docs/components/ros2_bridge.md), which the trajectory follows: a goal replaces the rest of the
# task once it has passed the checks a waypoint gets (docs/components/trajectory.md, "Goals"). On a ROS 2 machine with ROS_DOMAIN_ID=0 (this graph's
# domain) and Cyclone DDS on the same loopback configuration: `ros2 topic echo /joint_states`.
# Like every graph, it stays on the loopback interface with multicast off unless a hosts:
# section says otherwise.
include: solar_panel.yaml
graph: solar_panel_ros2
nodes:
  # Off the control loop: its own thread, triggered by the joint state; the timeout keeps it
  # taking goals when no joint state comes. 100 Hz of the simulated time.
  bridge:
    plugin: ros2_bridge
    trigger: [joint_state]
    dispatch: thread
    timeout_ms: 100
    params:
      rate_hz: 100
      status_rate_hz: 10
connections:
  # Deep enough that the decimation sees every joint state when the bridge's thread is late.
  - {from: driver.joint_state, to: bridge.joint_state, qos: {depth: 100}}
  - {from: controller.status, to: bridge.status, qos: {depth: 100}}
  # Goals from ROS 2 to the task: reliable, a few kept (the newest wins).
  - {from: bridge.goal, to: trajectory.new_goal, qos: {reliability: reliable, depth: 4}}
