# The paper's experiment on the KUKA LBR iiwa 14 (configs/scenes/iiwa14_panel.yaml): the same
# graph, laws, gains and thresholds as configs/solar_panel.yaml; only the robot, its pose, its
# task and its scene differ. The tool (iiwa_link_ee) pulls from (0.6995, 0, 0.2481) to
# (0.4995, 0, 0.2481) m in 6 s after a 2 s hold, pointing down (R = Ry(90 deg) of the link's
# frame), while the elbow swings away from the panel above it.
include: solar_panel.yaml
graph: iiwa14_panel
robot:
  urdf: ../../shared/robots/iiwa14_no_collision.urdf
  tip: iiwa_link_ee
  geometry: robots/iiwa14.geometry.yaml
  q0_deg: [0.0, 58.25, 0.0, -62.9, 0.0, 58.85, 0.0]
world:
  scene: scenes/iiwa14_panel.yaml
known:
  fixtures: known/iiwa14_panel.yaml
nodes:
  camera:
    params:
      position: [1.3, -0.8, 1.0]
      look_at: [0.3, 0.0, 0.6]
  trajectory:
    params:
      waypoints: [0.69947, 0.0, 0.24810, 0.49947, 0.0, 0.24810]
      orientation_wxyz: [0.70710678, 0.0, 0.70710678, 0.0]
  recorder:
    params:
      output_dir: recordings/iiwa14_panel
