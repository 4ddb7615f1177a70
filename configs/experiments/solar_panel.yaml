# The paper's experiment (Jiang et al. 2013, section 4; AVOIDANCE.md section 7) in simulation,
# every obstacle from the map of the cameras (configs/solar_panel_map_only.yaml: two depth
# cameras, fusion, the monitor on the map alone; nothing taken from the simulator's world):
# the baseline that hits the panel; the paper's law as printed (eq. 21, observer and speed
# bound off) with its three (M_N, D_N) sets; the same sets with the null-space disturbance
# observer, and set 1 with the self-motion speed bound (two named options of the law,
# docs/CONTROL_LAWS.md, deviations); a null-space stiffness of 20 N/m, and the stiffness of
# 90 N/m that gives the paper's hardware steady state (42 mm, 23 N); set 1 with every option
# on, also the two made for moving obstacles (the acceleration bound and the approach lead, off
# by default and in every other run). Last, one row with the panel a fixture the deployment
# declares (configs/known/solar_panel.yaml, the graph's known: section): exact, because the
# simulated world has the same panel where the cell's file says.
#   selfmotion experiment configs/experiments/solar_panel.yaml --out results/solar_panel
experiment: solar_panel
runs:
  - name: baseline
    label: "baseline, eq. 12 (arm angle held)"
    graph: ../solar_panel_baseline.yaml
    # The elbow runs into the panel; the contact leaves the tool at its goal position but turned
    # from its orientation, where it rests: the honest outcome is stalled.
    expect: {collided: true, outcome: stalled, fusion.clouds_lost: 0, fusion.clouds_dropped_no_pose: 0}
  # The paper's law as printed: eq. 21 with K_N = 0, no observer, no speed bound.
  - name: set1
    label: "M_N=0.02 kg, D_N=1 Ns/m"
    graph: ../solar_panel_map_only.yaml
    set: [controller.nullspace_avoidance.M_N=0.02, controller.nullspace_avoidance.D_N=1.0, &no_obs controller.nullspace_avoidance.observer_ms=0, &no_bound controller.nullspace_avoidance.max_joint_speed_ratio=0, &no_lead controller.nullspace_avoidance.approach_lead_ms=0, &no_accel controller.nullspace_avoidance.max_joint_acceleration_ratio=0]
    # No collision, the paper's thresholds; perception never overstates (1 mm) nor understates
    # by more than a 5 mm voxel's diagonal; every cloud fused.
    expect: &avoid {outcome: done, collided: false, min_distance_m: ">= 0.045", max_ee_error_m: "<= 0.001",
                    final_ee_error_m: "<= 0.0001", perception_overstated_cycles: "<= 0",
                    perception_understatement_max_m: "<= 0.00866", fusion.clouds_lost: 0,
                    fusion.clouds_dropped_no_pose: 0, deadline_misses: 0}
  - name: set2
    label: "M_N=0.02 kg, D_N=2 Ns/m"
    graph: ../solar_panel_map_only.yaml
    set: [controller.nullspace_avoidance.M_N=0.02, controller.nullspace_avoidance.D_N=2.0, *no_obs, *no_bound, *no_lead, *no_accel]
    expect: *avoid
  - name: set3
    label: "M_N=0, D_N=1 Ns/m"
    graph: ../solar_panel_map_only.yaml
    set: [controller.nullspace_avoidance.M_N=0.0, controller.nullspace_avoidance.D_N=1.0, *no_obs, *no_bound, *no_lead, *no_accel]
    expect: *avoid
  # Option: the null-space disturbance observer (observer_ms = 50).
  - name: observer_set1
    label: "observer, M_N=0.02, D_N=1"
    graph: ../solar_panel_map_only.yaml
    set: [controller.nullspace_avoidance.M_N=0.02, controller.nullspace_avoidance.D_N=1.0, controller.nullspace_avoidance.observer_ms=50, *no_bound, *no_lead, *no_accel]
    expect: *avoid
  - name: observer_set2
    label: "observer, M_N=0.02, D_N=2"
    graph: ../solar_panel_map_only.yaml
    set: [controller.nullspace_avoidance.M_N=0.02, controller.nullspace_avoidance.D_N=2.0, controller.nullspace_avoidance.observer_ms=50, *no_bound, *no_lead, *no_accel]
    expect: *avoid
  - name: observer_set3
    label: "observer, M_N=0, D_N=1"
    graph: ../solar_panel_map_only.yaml
    set: [controller.nullspace_avoidance.M_N=0.0, controller.nullspace_avoidance.D_N=1.0, controller.nullspace_avoidance.observer_ms=50, *no_bound, *no_lead, *no_accel]
    expect: *avoid
  # Option: the self-motion speed bound (half of every joint's limit). With K_N = 0 it never
  # engages in this task: the run is set 1's.
  - name: speed_bound_set1
    label: "speed bound, M_N=0.02, D_N=1"
    graph: ../solar_panel_map_only.yaml
    set: [controller.nullspace_avoidance.M_N=0.02, controller.nullspace_avoidance.D_N=1.0, *no_obs, controller.nullspace_avoidance.max_joint_speed_ratio=0.5, *no_lead, *no_accel]
    expect: *avoid
  # A null-space stiffness needs both options: without the speed bound the stiffness's pull
  # asks joint 1 for more than its limit and the joint faults (measured at K_N = 20 and 90).
  - name: stiff20_set1
    label: "K_N=20 N/m, M_N=0.02, D_N=1"
    graph: ../solar_panel_map_only.yaml
    set: [controller.nullspace_avoidance.K_N=20, controller.nullspace_avoidance.M_N=0.02, controller.nullspace_avoidance.D_N=1.0, &obs controller.nullspace_avoidance.observer_ms=50, &bound controller.nullspace_avoidance.max_joint_speed_ratio=0.5, *no_lead, *no_accel]
    expect: *avoid
  - name: stiff20_set2
    label: "K_N=20 N/m, M_N=0.02, D_N=2"
    graph: ../solar_panel_map_only.yaml
    set: [controller.nullspace_avoidance.K_N=20, controller.nullspace_avoidance.M_N=0.02, controller.nullspace_avoidance.D_N=2.0, *obs, *bound, *no_lead, *no_accel]
    expect: *avoid
  - name: stiff20_set3
    label: "K_N=20 N/m, M_N=0, D_N=1"
    graph: ../solar_panel_map_only.yaml
    set: [controller.nullspace_avoidance.K_N=20, controller.nullspace_avoidance.M_N=0.0, controller.nullspace_avoidance.D_N=1.0, *obs, *bound, *no_lead, *no_accel]
    expect: *avoid
  # The paper's hardware rests at 42 mm with 23 N pushing: the steady state of K_N = 90 at the
  # distance the controller sees. The map understates the truth by up to a voxel diagonal, so
  # the true distance there is a few millimetres more.
  - name: paper_hardware
    label: "K_N=90 N/m (the paper's hardware steady state)"
    graph: ../solar_panel_map_only.yaml
    set: [controller.nullspace_avoidance.K_N=90, controller.nullspace_avoidance.M_N=0.02, controller.nullspace_avoidance.D_N=1.0, *obs, *bound, *no_lead, *no_accel]
    expect: {outcome: done, collided: false, controller_final_distance_m: "0.040 .. 0.044", final_repulsion_N: "18 .. 26",
             final_distance_m: "0.040 .. 0.0487", perception_overstated_cycles: "<= 0", fusion.clouds_lost: 0}
  # Set 1 with every option of the law on (docs/CONTROL_LAWS.md): the observer, the speed bound,
  # and the two made for worlds that move, the acceleration bound and the approach lead, as the
  # benchmark runs them (docs/BENCHMARK.md); at rest they leave the paper's steady state as it is.
  - name: all_options
    label: "set 1, every option on (observer, bounds, approach lead)"
    graph: ../solar_panel_map_only.yaml
    set: [controller.nullspace_avoidance.M_N=0.02, controller.nullspace_avoidance.D_N=1.0,
          controller.nullspace_avoidance.approach_lead_ms=200, controller.nullspace_avoidance.max_joint_acceleration_ratio=1.5]
    expect: {outcome: done, collided: false, min_distance_m: ">= 0.045", max_ee_error_m: "<= 0.001",
             final_ee_error_m: "<= 0.0001", perception_overstated_cycles: "<= 0", fusion.clouds_lost: 0}
  # The panel a declared fixture (known: configs/known/solar_panel.yaml, as a cell's CAD gives
  # it; the simulation makes it exact), one camera; the paper's law as printed, set 1.
  - name: known_fixture_set1
    label: "set 1, the panel a declared fixture (known:)"
    graph: ../solar_panel.yaml
    set: [controller.nullspace_avoidance.M_N=0.02, controller.nullspace_avoidance.D_N=1.0, *no_obs, *no_bound, *no_lead, *no_accel]
    expect: {outcome: done, collided: false, min_distance_m: ">= 0.045", max_ee_error_m: "<= 0.001",
             final_ee_error_m: "<= 0.0001"}
plots:
  - file: fig5a_distance.png
    title: "Fig. 5(a): closest distance, arm to panel (simulator ground truth)"
    input: truth
    column: min_distance
    scale: 1000
    ylabel: "distance [mm]"
    lines: {d_safe: 50, d_lim: 10}
    runs: [baseline, set1, set2, set3, paper_hardware, known_fixture_set1]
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
  # The avoidance itself: the three sets come as close to the panel as one another.
  - {runs: [set1, set2, set3], key: min_distance_m, within: 0.001}
  # The paper's law leaves the null space a pure mass-damper: the plant's unmodelled mass and
  # friction make psi drift by about delta M_N / D_N, differently per set. Measured spread
  # 3.7 deg (docs/EXPERIMENT.md, "Why the sets differ").
  - {runs: [set1, set2, set3], key: arm_angle_change_deg, within: 4.0}
  # With the observer the null space is the mass-damper it is asked to be: 0.25 deg.
  - {runs: [observer_set1, observer_set2, observer_set3], key: arm_angle_change_deg, within: 0.5}
  - {runs: [observer_set1, observer_set2, observer_set3], key: final_distance_m, within: 0.002}
  - {runs: [stiff20_set1, stiff20_set2, stiff20_set3], key: final_distance_m, within: 0.001}
  - {runs: [stiff20_set1, stiff20_set2, stiff20_set3], key: arm_angle_change_deg, within: 0.1}
