# The fixture of the iiwa 14 panel cell as the deployment declares it (configs/iiwa14_panel.yaml,
# known:): the panel above the arm, measured exactly by the distance monitor. The simulated world
# (configs/scenes/iiwa14_panel.yaml) has the same panel.
scene: iiwa14_panel_cell
robot:
  urdf: ../../../shared/robots/iiwa14_no_collision.urdf
  base:
    position: [0, 0, 0]
    rpy: [0, 0, 0]
obstacles:
  - name: panel
    id: 1
    type: box
    size: [0.40, 0.40, 0.01]
    position: [0.2569, 0.0395, 0.7607]
    normal: [0, 0.5, 0.866]
