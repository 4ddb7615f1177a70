# The fixtures of the solar-panel cell as the deployment declares them (configs/solar_panel.yaml,
# known:): what a real cell would take from its CAD, not from the simulator. The distance monitor
# and the fallback planner measure them exactly; the camera's map gives everything else. The
# simulated world (configs/scenes/solar_panel.yaml) has the same panel: a run with this file
# rests on the fixture being where the cell says, which the simulation makes true.
scene: solar_panel_cell
robot:
  urdf: ../robots/hit_arm.urdf
  base:
    position: [0, 0, 0]
    rpy: [0, 0, 0]
obstacles:
  - name: panel
    id: 1
    type: box
    size: [0.40, 0.40, 0.01]
    position: [-0.1425, 0.2468, -0.200]
    normal: [-0.5, 0.866, 0]
