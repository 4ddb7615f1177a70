# No obstacles: the HIT arm alone, hanging from a base at the world origin.
scene: empty
robot:
  urdf: ../robots/hit_arm.urdf
obstacles: []
