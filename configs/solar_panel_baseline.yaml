# The paper's baseline in the same scene, perceived as the avoidance runs perceive it (two
# cameras, the map alone): the inverse_dynamics law (eq. 12, the arm angle held, no avoidance).
# Its elbow runs into the panel.
include: solar_panel_map_only.yaml
graph: solar_panel_baseline
nodes:
  controller:
    params:
      law: inverse_dynamics
  recorder:
    params:
      output_dir: recordings/solar_panel_baseline
