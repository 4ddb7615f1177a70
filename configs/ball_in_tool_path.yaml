# configs/moving_ball.yaml in the scene of scenes/ball_in_tool_path.yaml (docs/EXPERIMENT.md, "Moving
# obstacles"): sensors only, in lockstep.
include: moving_ball.yaml
graph: ball_in_tool_path
world:
  scene: scenes/ball_in_tool_path.yaml
nodes:
  # The task waits for the ball: up to 30 s.
  task:
    params:
      max_duration_s: 30.0
  recorder:
    params:
      output_dir: recordings/ball_in_tool_path
