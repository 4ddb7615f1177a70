# The paper's scene (scenes/solar_panel.yaml) with its panel taken away at t = 5 s, while the
# elbow is still avoiding it (configs/panel_removed.yaml): the map must clear it, and the run
# end normally.
scene: panel_removed
robot:
  urdf: ../robots/hit_arm.urdf
obstacles:
  - name: panel
    id: 1
    type: box
    size: [0.40, 0.40, 0.01]
    position: [-0.1425, 0.2468, -0.200]
    normal: [-0.5, 0.866, 0]
    motion:
      disappear_s: 5.0
