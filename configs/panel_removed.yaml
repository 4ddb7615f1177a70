# configs/moving_ball.yaml in the scene of scenes/panel_removed.yaml (docs/EXPERIMENT.md, "Moving
# obstacles"): sensors only, in lockstep.
include: moving_ball.yaml
graph: panel_removed
world:
  scene: scenes/panel_removed.yaml
nodes:
  recorder:
    params:
      output_dir: recordings/panel_removed
