# The paper's experiment (Jiang et al. 2013, section 4; AVOIDANCE.md section 7) in simulation:
# the baseline that hits the panel, the three (M_N, D_N) sets of the paper, a null-space
# stiffness of 20 N/m (the sets must agree to 0.1 deg), and the stiffness of 90 N/m that
# reproduces the paper's hardware steady state (42 mm, 23 N); last, set 1 with the panel taken
# from the cameras' map alone.
#   selfmotion experiment configs/experiments/solar_panel.yaml --out results/solar_panel
experiment: solar_panel
runs:
  - name: baseline
    label: "baseline, eq. 12 (arm angle held)"
    graph: ../solar_panel_baseline.yaml
    # The elbow runs into the panel; the contact leaves the tool at its goal position but turned
    # 0.23 rad (13 deg) from its orientation, where it rests: the honest outcome is stalled.
    expect: {collided: true, outcome: stalled}
  - name: set1
    label: "M_N=0.02 kg, D_N=1 Ns/m"
    graph: ../solar_panel.yaml
    set: [controller.nullspace_avoidance.M_N=0.02, controller.nullspace_avoidance.D_N=1.0]
    expect: &avoid {outcome: done, collided: false, min_distance_m: ">= 0.045", max_ee_error_m: "<= 0.001",
                    final_ee_error_m: "<= 0.0001"}
  - name: set2
    label: "M_N=0.02 kg, D_N=2 Ns/m"
    graph: ../solar_panel.yaml
    set: [controller.nullspace_avoidance.M_N=0.02, controller.nullspace_avoidance.D_N=2.0]
    expect: *avoid
  - name: set3
    label: "M_N=0, D_N=1 Ns/m"
    graph: ../solar_panel.yaml
    set: [controller.nullspace_avoidance.M_N=0.0, controller.nullspace_avoidance.D_N=1.0]
    expect: *avoid
  - name: stiff20_set1
    label: "K_N=20 N/m, M_N=0.02, D_N=1"
    graph: ../solar_panel.yaml
    set: [controller.nullspace_avoidance.K_N=20, controller.nullspace_avoidance.M_N=0.02, controller.nullspace_avoidance.D_N=1.0]
    expect: *avoid
  - name: stiff20_set2
    label: "K_N=20 N/m, M_N=0.02, D_N=2"
    graph: ../solar_panel.yaml
    set: [controller.nullspace_avoidance.K_N=20, controller.nullspace_avoidance.M_N=0.02, controller.nullspace_avoidance.D_N=2.0]
    expect: *avoid
  - name: stiff20_set3
    label: "K_N=20 N/m, M_N=0, D_N=1"
    graph: ../solar_panel.yaml
    set: [controller.nullspace_avoidance.K_N=20, controller.nullspace_avoidance.M_N=0.0, controller.nullspace_avoidance.D_N=1.0]
    expect: *avoid
  - name: paper_hardware
    label: "K_N=90 N/m (the paper's hardware steady state)"
    graph: ../solar_panel.yaml
    set: [controller.nullspace_avoidance.K_N=90, controller.nullspace_avoidance.M_N=0.02, controller.nullspace_avoidance.D_N=1.0]
    expect: {outcome: done, collided: false, final_distance_m: "0.040 .. 0.044", final_repulsion_N: "20 .. 26"}
  - name: map_only
    label: "set 1, the panel from the map of two cameras only"
    graph: ../solar_panel_map_only.yaml
    set: [controller.nullspace_avoidance.M_N=0.02, controller.nullspace_avoidance.D_N=1.0]
    # Perception never overstates (1 mm) nor understates by more than a 5 mm voxel's diagonal.
    expect: {outcome: done, collided: false, min_distance_m: ">= 0.045", max_ee_error_m: "<= 0.001",
             final_ee_error_m: "<= 0.0001", perception_overstated_cycles: "<= 0",
             perception_understatement_max_m: "<= 0.00866"}
plots:
  - file: fig5a_distance.png
    title: "Fig. 5(a): closest distance, arm to panel (simulator ground truth)"
    input: truth
    column: min_distance
    scale: 1000
    ylabel: "distance [mm]"
    lines: {d_safe: 50, d_lim: 10}
    runs: [baseline, set1, set2, set3, paper_hardware]
  - file: fig5b_repulsion.png
    title: "Fig. 5(b): virtual repulsion"
    input: status
    column: repulsion
    ylabel: "repulsion [N]"
    runs: [set1, set2, set3, paper_hardware]
  - file: fig5c_arm_angle.png
    title: "Fig. 5(c): arm angle"
    input: status
    column: psi
    scale: 57.29577951308232
    ylabel: "arm angle [deg]"
    runs: [baseline, set1, set2, set3, paper_hardware]
  - file: fig6_ee_error.png
    title: "Fig. 6: end-effector position error"
    input: status
    column: ee_position_error
    scale: 1000
    ylabel: "error [mm]"
    runs: [baseline, set1, set2, set3, paper_hardware]
agree:
  - {runs: [set1, set2, set3], key: final_distance_m, within: 0.001}
  - {runs: [set1, set2, set3], key: arm_angle_change_deg, within: 2.0}
  - {runs: [stiff20_set1, stiff20_set2, stiff20_set3], key: final_distance_m, within: 0.001}
  - {runs: [stiff20_set1, stiff20_set2, stiff20_set3], key: arm_angle_change_deg, within: 0.1}
