# The fixtures of the in-plane-obstacle cell as the deployment declares them
# (configs/in_plane_obstacle.yaml, known:): the panel and the post, measured exactly by the
# distance monitor and the fallback planner. The simulated world
# (configs/scenes/in_plane_obstacle.yaml) has the same two.
scene: in_plane_obstacle_cell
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
