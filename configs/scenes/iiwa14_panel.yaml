# The paper's experiment on another S-R-S arm: the KUKA LBR iiwa 14 (../shared/robots), standing
# upright on a base at the world origin (W and B coincide, z up). Its tool, pointing down at
# (0.70, 0, 0.25) m, is pulled 0.20 m toward the base; with the arm angle held, the elbow rises
# from (0.36, 0, 0.58) to about (0.26, 0, 0.69) m. The panel hangs above that path, tilted 30
# degrees about x so that its face looks down and toward -y: held at the arm angle, the upper
# arm's capsule (radius 0.08 m) ends about 4 mm into it; swinging the elbow toward -y clears it. The
# tilt keeps the panel out of the arm plane (an obstacle in the plane gives self-motion no
# leverage, AVOIDANCE.md section 5). docs/EXPERIMENT.md, "The same experiment on the iiwa 14".
scene: iiwa14_panel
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
