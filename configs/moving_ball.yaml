# A ball crossing toward the elbow while the tool does the paper's task, from sensors only: the
# two-camera map of configs/solar_panel_map_only.yaml, in lockstep (docs/EXPERIMENT.md, "Moving
# obstacles"). The cameras send their rays without a return as free up to 1.5 m, so that the
# space the ball has left is cleared.
include: solar_panel_map_only.yaml
graph: moving_ball
nodes:
  sim:
    params:
      scene: scenes/moving_ball.yaml
  camera:
    params:
      scene: scenes/moving_ball.yaml
      clear_range: 1.5
  recorder:
    params:
      output_dir: recordings/moving_ball
