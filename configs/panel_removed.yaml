# configs/moving_ball.yaml in the scene of scenes/panel_removed.yaml (docs/EXPERIMENT.md, "Moving
# obstacles"): sensors only, in lockstep.
include: moving_ball.yaml
graph: panel_removed
nodes:
  sim:
    params:
      scene: scenes/panel_removed.yaml
  camera:
    params:
      scene: scenes/panel_removed.yaml
  recorder:
    params:
      output_dir: recordings/panel_removed
