# Collision capsules of the KUKA LBR iiwa 14 (../shared/robots/iiwa14_no_collision.urdf, which
# has no collision geometry of its own). Same schema as hit_arm.geometry.yaml. The radii are the
# project's estimates, chosen to enclose the arm's housings; they are not KUKA data.
robot: iiwa14
urdf: ../../../shared/robots/iiwa14_no_collision.urdf
tip_frame: iiwa_link_ee
capsules:
  - {name: base, from: base, to: S, radius: 0.09, links: [iiwa_link_0, iiwa_link_1]}
  - {name: upper_arm, from: S, to: E, radius: 0.08, links: [iiwa_link_2, iiwa_link_3]}
  - {name: forearm, from: E, to: W, radius: 0.075, links: [iiwa_link_4, iiwa_link_5]}
  - {name: wrist, from: W, to: tip, radius: 0.065, links: [iiwa_link_6, iiwa_link_7, iiwa_link_ee]}
