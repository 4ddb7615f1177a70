# The benchmark of many worlds (docs/BENCHMARK.md): the paper's task on 210 seeded random
# scenes, from sensors only, the arm-angle law side by side with the gradient-projection peer
# law, the baseline (the arm angle held, no perception) classifying each scene.
#   selfmotion experiment configs/experiments/benchmark.yaml --jobs 2 --out results/benchmark
#
# A scene is the empty world plus one obstacle drawn from a family. The spheres and capsules are
# placed beside the reference run's elbow (the baseline on the empty world) at a drawn time and
# side; fixed, or arriving there at a drawn speed and leaving again. The panels are the paper's
# panel moved, turned, tilted and resized. A scene is invalid when the arm starts within d_safe
# of its obstacle, hard when the baseline collides, easy otherwise. A run succeeds when it is
# done, never collides nor comes nearer than d_lim (simulator truth), and keeps the tool within
# 1 mm while it moves and 0.1 mm at rest.
experiment: benchmark
scenes:
  seed: 2026
  base: ../scenes/empty.yaml
  geometry: ../robots/hit_arm.geometry.yaml
  reference: baseline
  classify: baseline
  d_safe: 0.05
  d_lim: 0.01
  families:
    # The paper's panel (../scenes/solar_panel.yaml), within 4 cm, 25 deg about the vertical and
    # 15 deg of tilt of where the paper put it; each edge 0.3-0.5 m.
    - name: panel
      kind: panel
      count: 40
      position: [-0.1425, 0.2468, -0.200]
      normal: [-0.5, 0.866, 0]
      thickness_m: 0.01
      edge_m: [0.3, 0.5]
      offset_m: 0.04
      turn_deg: 25
      tilt_deg: 15
    - name: ball
      kind: sphere
      count: 40
      radius_m: [0.03, 0.07]
      time_s: [5.0, 7.5]
      clearance_m: [-0.03, 0.005]
    - name: capsule
      kind: capsule
      count: 40
      radius_m: [0.02, 0.05]
      length_m: [0.1, 0.3]
      time_s: [5.0, 7.5]
      clearance_m: [-0.03, 0.005]
    - name: moving_ball
      kind: sphere
      count: 45
      radius_m: [0.03, 0.07]
      time_s: [3.0, 7.0]
      clearance_m: [-0.03, 0.005]
      moving: true
      speed_m_s: [0.05, 0.25]
      dwell_s: [0.5, 2.0]
    - name: moving_capsule
      kind: capsule
      count: 45
      radius_m: [0.02, 0.05]
      length_m: [0.1, 0.3]
      time_s: [3.0, 7.0]
      clearance_m: [-0.03, 0.005]
      moving: true
      speed_m_s: [0.05, 0.25]
      dwell_s: [0.5, 2.0]
runs:
  - name: baseline
    label: "baseline (arm angle held)"
    graph: ../benchmark_baseline.yaml
    scene: [world.scene]
  - name: arm_angle
    label: "nullspace_avoidance (arm angle)"
    graph: ../benchmark_arm_angle.yaml
    scene: [world.scene]
    expect: {hard_success_rate: ">= 0.98"}
  - name: gradient
    label: "gradient_projection (peer law)"
    graph: ../benchmark_gradient.yaml
    scene: [world.scene]
