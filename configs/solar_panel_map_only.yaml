# The paper's experiment with nothing known in advance: the monitor measures the panel from the
# map alone, fused from a rig of two depth cameras. The first is the main graph's; the second
# looks into the gap between elbow and panel from beside the panel, where the first camera's
# view is blocked by the elbow itself (docs/PERCEPTION.md, "In the paper's run").
include: solar_panel.yaml
graph: solar_panel_map_only
# No fixtures are declared: the monitor (and a planner) know the world only from the map.
known:
  fixtures: ""
nodes:
  camera:
    params:
      position: [0.45, -0.55, 0.05, 0.68, 0.03, 0.10]
      look_at: [-0.12, 0.22, -0.30, -0.12, 0.22, -0.30]
  recorder:
    params:
      output_dir: recordings/solar_panel_map_only
