# configs/in_plane_obstacle.yaml without the fallback: the planner only reports its triggers.
# Self-motion alone stalls between the panel and the post; the trajectory holds there, nothing
# collides, and the summary says stalled: true (task_done: false).
include: in_plane_obstacle.yaml
graph: in_plane_obstacle_no_fallback
nodes:
  planner:
    params:
      enabled: false
  task:
    params:
      max_duration_s: 16.0
  recorder:
    params:
      output_dir: recordings/in_plane_obstacle_no_fallback
