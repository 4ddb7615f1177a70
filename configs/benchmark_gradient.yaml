# The benchmark's peer law (docs/BENCHMARK.md, docs/CONTROL_LAWS.md): benchmark_arm_angle.yaml's graph,
# sensors and inner loop with the gradient-projection law of solar_panel_gradient.yaml, so
# that the two runs differ only in the null-space strategy.
include: benchmark_arm_angle.yaml
graph: benchmark_gradient
nodes:
  controller:
    params:
      law: gradient_projection
    laws:
      gradient_projection:
        K: 6.0
        d_safe: 0.05
        d_lim: 0.01
        gradient_gain: 650.0
        # The same options for moving obstacles as the arm-angle run.
        approach_lead_ms: 200
        max_joint_acceleration_ratio: 1.5
        joint_damping: 50.0
        kp_position: 7500
        kd_position: 150
        ki_position: 125000
        kp_orientation: 7500
        kd_orientation: 150
        ki_orientation: 125000
  recorder:
    params:
      output_dir: recordings/benchmark_gradient
