# Collision capsules of hit_arm (hit_arm.urdf), for the distance monitor and the viewer.
# A capsule is the segment between two points of the arm, swept by `radius` [m]. Points are
# S, E, W (the shoulder, elbow and wrist centres the arm library finds; see docs/ARM.md), `base`
# (the base frame origin) and `tip` (the tip frame). `links` names the URDF links it encloses.
# The radius is AVOIDANCE.md section 7's link radius; the avoidance uses the upper arm, the
# forearm and the triangle S-E-W between them (section 5).
robot: hit_arm
urdf: hit_arm.urdf
tip_frame: tool0
capsules:
  - {name: base, from: base, to: S, radius: 0.04, links: [link_1]}
  - {name: upper_arm, from: S, to: E, radius: 0.04, links: [link_2, link_3]}
  - {name: forearm, from: E, to: W, radius: 0.04, links: [link_4, link_5]}
  - {name: wrist, from: W, to: tip, radius: 0.04, links: [link_6, link_7, tool0]}
