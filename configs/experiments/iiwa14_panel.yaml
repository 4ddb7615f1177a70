# The paper's experiment on the KUKA LBR iiwa 14 (configs/iiwa14_panel.yaml): the baseline that
# hits the panel and the paper's three (M_N, D_N) sets, held to the same thresholds as on the
# paper's arm (configs/experiments/solar_panel.yaml).
#   selfmotion experiment configs/experiments/iiwa14_panel.yaml --out results/iiwa14_panel
experiment: iiwa14_panel
runs:
  - name: baseline
    label: "baseline, eq. 12 (arm angle held)"
    graph: ../iiwa14_panel_baseline.yaml
    # The upper arm runs 0.3 mm into the panel, yet the tool reaches its goal pose and rests.
    expect: {collided: true, outcome: done}
  - name: set1
    label: "M_N=0.02 kg, D_N=1 Ns/m"
    graph: ../iiwa14_panel.yaml
    set: [controller.nullspace_avoidance.M_N=0.02, controller.nullspace_avoidance.D_N=1.0]
    expect: &avoid {outcome: done, collided: false, min_distance_m: ">= 0.045", max_ee_error_m: "<= 0.001",
                    final_ee_error_m: "<= 0.0001"}
  - name: set2
    label: "M_N=0.02 kg, D_N=2 Ns/m"
    graph: ../iiwa14_panel.yaml
    set: [controller.nullspace_avoidance.M_N=0.02, controller.nullspace_avoidance.D_N=2.0]
    expect: *avoid
  - name: set3
    label: "M_N=0, D_N=1 Ns/m"
    graph: ../iiwa14_panel.yaml
    set: [controller.nullspace_avoidance.M_N=0.0, controller.nullspace_avoidance.D_N=1.0]
    expect: *avoid
plots:
  - file: distance.png
    title: "iiwa 14: closest distance, arm to panel (simulator ground truth)"
    input: truth
    column: min_distance
    scale: 1000
    ylabel: "distance [mm]"
    lines: {d_safe: 50, d_lim: 10}
    runs: [baseline, set1, set2, set3]
  - file: arm_angle.png
    title: "iiwa 14: arm angle"
    input: status
    column: psi
    scale: 57.29577951308232
    ylabel: "arm angle [deg]"
    runs: [baseline, set1, set2, set3]
  - file: ee_error.png
    title: "iiwa 14: end-effector position error"
    input: status
    column: ee_position_error
    scale: 1000
    ylabel: "error [mm]"
    runs: [baseline, set1, set2, set3]
agree:
  - {runs: [set1, set2, set3], key: final_distance_m, within: 0.001}
  - {runs: [set1, set2, set3], key: arm_angle_change_deg, within: 2.0}
