# A ball (r = 5 cm) that comes into the tool's own path, where self-motion cannot help (it moves
# the elbow, not the wrist): it rolls in from -y at 0.2 m/s between t = 2.0 and 4.0 s onto the
# task's goal, (0, 0, -0.5), stays until 9.0 s and leaves the way it came by 11.0 s
# (configs/ball_in_tool_path.yaml). The tool, on its way from (0.2, 0, -0.5), must stop short of
# it in emergency and finish the task after it has gone.
scene: ball_in_tool_path
robot:
  urdf: ../robots/hit_arm.urdf
obstacles:
  - name: ball
    id: 1
    type: sphere
    radius: 0.05
    position: [0.0, -0.40, -0.5]
    motion:
      interpolation: linear
      waypoints:
        - {t: 2.0, position: [0.0, -0.40, -0.5]}
        - {t: 4.0, position: [0.0, 0.0, -0.5]}
        - {t: 9.0, position: [0.0, 0.0, -0.5]}
        - {t: 11.0, position: [0.0, -0.40, -0.5]}
