# A forearm-sized capsule (r = 4 cm, 0.3 m long, upright) that sweeps in toward the HIT arm's
# elbow at 0.3 m/s while the tool does the paper's task, stays 2 s and leaves the way it came
# (configs/capsule_sweep.yaml). It comes along the paper panel's normal (-0.5, 0.866, 0), as the
# ball of scenes/moving_ball.yaml does: from 0.42 m to 0.12 m of the elbow's start (its surface
# then 4 cm from the elbow's surface, had the elbow stayed) between t = 3.0 and 4.0 s, back out
# between 6.0 and 7.0 s. Nothing else is in the world.
scene: capsule_sweep
robot:
  urdf: ../robots/hit_arm.urdf
obstacles:
  - name: capsule
    id: 1
    type: capsule
    radius: 0.04
    length: 0.3
    position: [-0.170, 0.584, -0.43]
    motion:
      interpolation: linear
      waypoints:
        - {t: 3.0, position: [-0.170, 0.584, -0.43]}
        - {t: 4.0, position: [-0.020, 0.324, -0.43]}
        - {t: 6.0, position: [-0.020, 0.324, -0.43]}
        - {t: 7.0, position: [-0.170, 0.584, -0.43]}
