# A ball (r = 5 cm) that crosses toward the HIT arm's elbow at 0.2 m/s while the tool moves
# (configs/moving_ball.yaml). At the paper's start pose the elbow is at about (0.04, 0.22, -0.43);
# the ball comes in along the paper panel's normal (-0.5, 0.866, 0), from 0.42 m to 0.12 m of
# the elbow's start (its surface 3 cm from the elbow's surface had the elbow stayed), between
# t = 3.0 and 4.5 s, and stays there.
scene: moving_ball
robot:
  urdf: ../robots/hit_arm.urdf
obstacles:
  - name: ball
    id: 1
    type: sphere
    radius: 0.05
    position: [-0.170, 0.584, -0.43]
    motion:
      interpolation: linear
      waypoints:
        - {t: 3.0, position: [-0.170, 0.584, -0.43]}
        - {t: 4.5, position: [-0.020, 0.324, -0.43]}
