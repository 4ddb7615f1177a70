# Moving obstacles (docs/EXPERIMENT.md, "Moving obstacles"): the paper's task and law while
# things move around the arm, every obstacle from the map of three depth cameras at 10 Hz
# (configs/moving_ball.yaml: seen-through clearing, rays without a return up to 1.5 m), in
# lockstep, nothing taken from the simulator's world.
#   selfmotion experiment configs/experiments/moving_obstacles.yaml --out results/moving_obstacles
#
# The perceived distance of a moving obstacle lags: the map at time t holds the scans up to
# t - L (L = 100 ms, the monitor's map_latency_ms), and the newest of them is up to one frame
# older (100 ms at 10 Hz). An obstacle moving at v can therefore be seen up to v (L + 1/rate)
# farther than it is: 40 mm at 0.2 m/s, 60 mm at 0.3 m/s. Static obstacles: 1 mm at most. One run
# takes the cameras to 30 Hz (L = 34 ms), where the bound is 13.5 mm at 0.2 m/s.
experiment: moving_obstacles
runs:
  # A ball (r = 5 cm) crossing toward the elbow at 0.2 m/s while the tool moves: self-motion.
  - name: ball_cross
    label: "ball toward the elbow, 0.2 m/s"
    graph: ../moving_ball.yaml
    expect: {outcome: done, collided: false, min_distance_m: ">= 0.01", max_ee_error_m: "<= 0.001",
             final_ee_error_m: "<= 0.0001", perception_overstatement_max_m: "<= 0.04", reaction_ms: "<= 200",
             fusion.clouds_lost: 0, fusion.clouds_dropped_no_pose: 0}
  # The same ball with the cameras at 30 Hz and L = 34 ms (a frame): seen up to
  # 0.2 m/s x (34 + 33) ms = 13.5 mm farther than it is. Fusion clears only what the scans saw
  # through (cast_rays false), which keeps up with three cameras at 30 Hz (docs/PERCEPTION.md).
  - name: ball_cross_30hz
    label: "ball toward the elbow, cameras at 30 Hz"
    graph: ../moving_ball.yaml
    set: [camera.rate_hz=30, monitor.map_latency_ms=34, fusion.cast_rays=false]
    expect: {outcome: done, collided: false, min_distance_m: ">= 0.01", max_ee_error_m: "<= 0.001",
             final_ee_error_m: "<= 0.0001", perception_overstatement_max_m: "<= 0.0135", reaction_ms: "<= 67",
             fusion.clouds_lost: 0, fusion.clouds_dropped_no_pose: 0}
  # A forearm-sized capsule sweeping in at 0.3 m/s, 2 s beside the elbow, then away: the elbow
  # yields and, with K_N = 20, comes back once the map has cleared it.
  - name: capsule_sweep
    label: "capsule in and out, 0.3 m/s (K_N = 20)"
    graph: ../capsule_sweep.yaml
    expect: {outcome: done, collided: false, min_distance_m: ">= 0.01", max_ee_error_m: "<= 0.001",
             final_ee_error_m: "<= 0.0001", perception_overstatement_max_m: "<= 0.06", reaction_ms: "<= 200",
             arm_angle_max_deg: ">= 5", arm_angle_change_deg: "-1 .. 1", controller_final_distance_m: ">= 0.199",
             fusion.clouds_lost: 0, fusion.clouds_dropped_no_pose: 0}
  # A ball in the tool's own path, where self-motion cannot help: the tool is held in emergency
  # short of it and finishes the task once it has gone. Its reaction_ms counts to the emergency,
  # which starts at d_lim, not d_safe: there is no repulsion on the wrist to come first.
  - name: ball_in_tool_path
    label: "ball in the tool's path (held, then done)"
    graph: ../ball_in_tool_path.yaml
    expect: {outcome: done, collided: false, min_distance_m: ">= 0.002", emergency_cycles: ">= 1000",
             max_ee_error_m: "<= 0.001", final_ee_error_m: "<= 0.0001", perception_overstatement_max_m: "<= 0.04",
             controller_final_distance_m: ">= 0.199", fusion.clouds_lost: 0,
             fusion.clouds_dropped_no_pose: 0}
  # The paper's panel taken away at t = 5 s, while the elbow avoids it: the map clears it.
  - name: panel_removed
    label: "the paper's panel removed at 5 s"
    graph: ../panel_removed.yaml
    expect: {outcome: done, collided: false, min_distance_m: ">= 0.045", max_ee_error_m: "<= 0.001",
             final_ee_error_m: "<= 0.0001", perception_overstated_cycles: "<= 0", controller_final_distance_m: ">= 0.199",
             fusion.clouds_lost: 0, fusion.clouds_dropped_no_pose: 0}
plots:
  - file: distance.png
    title: "closest distance, arm to obstacle (simulator ground truth)"
    input: truth
    column: min_distance
    scale: 1000
    ylabel: "distance [mm]"
    lines: {d_safe: 50, d_lim: 10}
  - file: distance_seen.png
    title: "closest distance as the controller saw it (from the map)"
    input: status
    column: d_min
    scale: 1000
    ylabel: "distance [mm]"
    lines: {d_safe: 50, d_lim: 10}
  - file: repulsion.png
    title: "virtual repulsion"
    input: status
    column: repulsion
    ylabel: "repulsion [N]"
  - file: arm_angle.png
    title: "arm angle"
    input: status
    column: psi
    scale: 57.29577951308232
    ylabel: "arm angle [deg]"
  - file: ee_error.png
    title: "end-effector position error"
    input: status
    column: ee_position_error
    scale: 1000
    ylabel: "error [mm]"
