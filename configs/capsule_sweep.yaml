# configs/moving_ball.yaml in the scene of scenes/capsule_sweep.yaml (docs/EXPERIMENT.md, "Moving
# obstacles"): sensors only, in lockstep.
include: moving_ball.yaml
graph: capsule_sweep
world:
  scene: scenes/capsule_sweep.yaml
nodes:
  # A null-space stiffness (with the observer and the speed bound it needs) brings the elbow back
  # once the capsule has gone.
  controller:
    laws:
      nullspace_avoidance:
        K_N: 20.0
        observer_ms: 50
        max_joint_speed_ratio: 0.5
  recorder:
    params:
      output_dir: recordings/capsule_sweep
