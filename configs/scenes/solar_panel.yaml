# The paper's experiment (Jiang et al. 2013, section 4), in the reading of AVOIDANCE.md section 7.
# World W is z-up; the HIT arm's base B sits at the world origin, unrotated: the URDF itself makes
# the arm hang (joint 1 along -z, shoulder at (0, 0, -0.10)), so W and B coincide here.
#
# The fixed panel stands vertically, 0.348 m from the base, where the baseline controller's
# elbow runs into it: 0.01 m thick (along its normal, the obstacle's z axis), 0.40 x 0.40 m.
# The second panel, the one the end effector pulls, is not modelled: it is rigidly held by the
# tool, the controller's model and the map's self-filter know nothing of it, and the paper gives
# no mass for it (docs/SCENES.md, "The solar-panel scene").
scene: solar_panel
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
