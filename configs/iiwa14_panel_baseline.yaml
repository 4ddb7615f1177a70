# The baseline on the iiwa 14: configs/iiwa14_panel.yaml with the inverse_dynamics law (eq. 12,
# the arm angle held, no avoidance). Its upper arm runs into the panel.
include: iiwa14_panel.yaml
graph: iiwa14_panel_baseline
nodes:
  controller:
    params:
      law: inverse_dynamics
  recorder:
    params:
      output_dir: recordings/iiwa14_panel_baseline
