# The paper's scene (scenes/solar_panel.yaml) with a post in the way: the fixed panel pushes the
# elbow away by self-motion, and the post stands in the arm plane the elbow turns into, across
# the path the elbow's arc takes. Between the two, the arm angle has no way out: d(psi) has its
# maximum where the elbow is (AVOIDANCE.md §5, "psi at a local maximum of d(psi)"), Q ~ 0, and
# self-motion alone stalls. At the goal pose the family of arm angles is open again beyond the
# post (psi < -65 deg) and beyond the panel (psi > +55 deg), so a global plan can get there.
scene: in_plane_obstacle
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
  - name: post
    id: 2
    type: box
    size: [0.06, 0.06, 0.08]
    position: [-0.274, 0.050, -0.387]
    rpy: [0, 0, 0]
