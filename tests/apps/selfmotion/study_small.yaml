# A six-scene study for the test suite (study_test.cpp): configs/experiments/benchmark.yaml's
# runs on one scene of each kind, plus a ball at the start pose (an invalid scene, by
# construction) and one 10 cm clear of the elbow's path (easy: the baseline passes it).
experiment: study_small
scenes:
  seed: 1
  base: ../../../configs/scenes/empty.yaml
  geometry: ../../../configs/robots/hit_arm.geometry.yaml
  reference: baseline
  classify: baseline
  families:
    - {name: panel, kind: panel, count: 1, position: [-0.1425, 0.2468, -0.200], normal: [-0.5, 0.866, 0],
       edge_m: [0.3, 0.5], offset_m: 0.02}
    - {name: ball, kind: sphere, count: 1, radius_m: [0.03, 0.07], time_s: [5.5, 7.0], clearance_m: [-0.03, -0.01]}
    - {name: moving_capsule, kind: capsule, count: 1, radius_m: [0.02, 0.05], length_m: [0.1, 0.3],
       time_s: [4.0, 6.0], clearance_m: [-0.03, -0.01], moving: true, speed_m_s: [0.05, 0.15]}
    - {name: moving_ball, kind: sphere, count: 1, radius_m: [0.03, 0.07], time_s: [4.0, 6.0],
       clearance_m: [-0.03, -0.01], moving: true, speed_m_s: [0.05, 0.15]}
    - {name: far_ball, kind: sphere, count: 1, radius_m: 0.04, time_s: 5.0, clearance_m: 0.1}
    - {name: start_ball, kind: sphere, count: 1, radius_m: 0.04, time_s: 0.5, clearance_m: 0.0}
runs:
  - name: baseline
    graph: ../../../configs/benchmark_baseline.yaml
    scene: [world.scene]
  - name: arm_angle
    graph: ../../../configs/benchmark_arm_angle.yaml
    scene: [world.scene]
  - name: gradient
    graph: ../../../configs/benchmark_gradient.yaml
    scene: [world.scene]
