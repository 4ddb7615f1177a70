# A ball crossing toward the elbow while the tool does the paper's task, from sensors only: the
# map of configs/solar_panel_map_only.yaml's two cameras and a third, in lockstep
# (docs/EXPERIMENT.md, "Moving obstacles"). The cameras send their rays without a return as free up to 1.5 m, and fusion
# clears every occupied voxel a scan sees through (seen_through_bin_mrad, docs/PERCEPTION.md),
# so that the space the ball has left is cleared.
include: solar_panel_map_only.yaml
graph: moving_ball
world:
  scene: scenes/moving_ball.yaml
nodes:
  # A third camera, from the other side (-x, -y), sees what the tool hides from the first two when
  # it stops in front of an obstacle in its own path (configs/ball_in_tool_path.yaml).
  camera:
    params:
      position: [0.45, -0.55, 0.05, 0.68, 0.03, 0.10, -0.45, -0.45, -0.10]
      look_at: [-0.12, 0.22, -0.30, -0.12, 0.22, -0.30, 0.05, 0.0, -0.45]
      clear_range: 1.5
  fusion:
    params:
      seen_through_bin_mrad: 10.0
  recorder:
    params:
      output_dir: recordings/moving_ball
