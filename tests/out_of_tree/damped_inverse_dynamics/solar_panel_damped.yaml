# The paper's experiment (configs/solar_panel.yaml) with the out-of-tree law. Lives beside the
# graph it includes: copy it to <prefix>/share/selfmotion/configs/ (paths in a graph resolve
# against the folder of the file that is run). The controller hosts the law with the same inner
# loop gains as the built-in laws; the `law:` line swaps it in.
include: solar_panel.yaml
nodes:
  controller:
    params: {law: damped_inverse_dynamics}
    laws:
      damped_inverse_dynamics:
        kp_position: 7500
        kd_position: 150
        ki_position: 125000
        kp_orientation: 7500
        kd_orientation: 150
        ki_orientation: 125000
        D_N: 10.0
        K_N: 0.0
