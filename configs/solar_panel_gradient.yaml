# The paper's experiment from the cameras' map alone (solar_panel_map_only.yaml), with the peer
# law: the repulsion gradient projected into the task's null space (gradient_projection,
# docs/CONTROL_LAWS.md) in place of the arm-angle law. Same scene, plant, cameras, repulsion
# (K, d_safe, d_lim) and inner loop (PID at omega = 50 rad/s); only the null-space strategy
# differs. Its null space has the arm-angle law's impedance carried into joint space (the
# law's defaults, written out): k_g = 1 / (M_N rho0^2) = 650 1/(kg m^2) with M_N = 0.02 kg and the
# elbow lever rho0 = 0.28 m at the start pose, D_q = D_N / M_N = 50 1/s. A heavier null space,
# gradient_gain 1 (the inverse of the shoulder joints' inertia, 0.2-0.9 kg m^2) and
# joint_damping 10, is too slow for the panel: the elbow reaches d_lim and joint 1 hits its
# velocity limit (docs/CONTROL_LAWS.md, "gradient_projection (the peer law)").
include: solar_panel_map_only.yaml
graph: solar_panel_gradient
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
        joint_damping: 50.0
        kp_position: 7500
        kd_position: 150
        ki_position: 125000
        kp_orientation: 7500
        kd_orientation: 150
        ki_orientation: 125000
  recorder:
    params:
      output_dir: recordings/solar_panel_gradient
