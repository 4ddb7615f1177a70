# bench_viewer's graph: the paper's experiment with its controller timed (timed_controller, the
# controller's own plugin with each step timed). bench_viewer sets the ports and adds --view.
# The robot:, world: and known: sections of the included graph keep naming their files.
include: ../../../configs/solar_panel.yaml
graph: bench_viewer
nodes:
  controller:
    plugin: timed_controller
    # As on an arm's real-time box: the control step at SCHED_FIFO, the viewer (a 30 Hz reader
    # on its own thread) and everything else at normal priority.
    realtime: {priority: 80}
