# bench_viewer's graph: the paper's experiment with its controller timed (timed_controller, the
# controller's own plugin with each step timed). bench_viewer sets the ports and adds --view.
# Relative paths resolve against this file, so the included graph's files are named again here.
include: ../../../configs/solar_panel.yaml
graph: bench_viewer
nodes:
  sim:
    params: {scene: ../../../configs/scenes/solar_panel.yaml, geometry: ../../../configs/robots/hit_arm.geometry.yaml}
  driver:
    params: {urdf: ../../../configs/robots/hit_arm.urdf}
  camera:
    params: {scene: ../../../configs/scenes/solar_panel.yaml, geometry: ../../../configs/robots/hit_arm.geometry.yaml}
  fusion:
    params: {geometry: ../../../configs/robots/hit_arm.geometry.yaml}
  monitor:
    params: {scene: ../../../configs/scenes/solar_panel.yaml, geometry: ../../../configs/robots/hit_arm.geometry.yaml}
  controller:
    plugin: timed_controller
    # As on an arm's real-time box: the control step at SCHED_FIFO, the viewer (a 30 Hz reader
    # on its own thread) and everything else at normal priority.
    realtime: {priority: 80}
    params: {urdf: ../../../configs/robots/hit_arm.urdf}
