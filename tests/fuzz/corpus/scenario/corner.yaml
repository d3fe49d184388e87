# corner — the paper's "simple corner": an L-shaped corridor 3 m wide with
# 3 m walls. The UAV flies along +x (y in [-1.5, 1.5]) and turns 90° left
# around the inner wall corner at (6, 1.5) into the second leg (x in [6, 9]).
# Once the UAV's x exceeds 5 m a pedestrian starts walking from deep in the
# second leg toward the corner. The inner wall (x in [5.5, 6], y >= 1.5) hides
# the whole second leg until the UAV is past the corner: a UAV hugging the
# inner wall, or a camera fixed along the flight direction (+x, facing the far
# wall), sees the pedestrian only when it is already close; a camera turned
# early toward the occluded leg sees it seconds sooner.
name: corner
bounds: [-5, -3, 10.5, 17]
start: [0, 0, 1.2]
goal: [7.5, 12, 1.2]
time_limit: 30
static:
  - box: {min: [-4, -2, 0], max: [9.5, -1.5, 3]}    # outer wall of the first leg
  - box: {min: [-4, 1.5, 0], max: [6, 2, 3]}        # inner wall of the first leg
  - box: {min: [9, -2, 0], max: [9.5, 16, 3]}       # outer wall of the second leg
  - box: {min: [5.5, 1.5, 0], max: [6, 16, 3]}      # inner wall of the second leg (the occluder)
  - box: {min: [-4.5, -2, 0], max: [-4, 2, 3]}      # closes the first leg behind the start
  - box: {min: [5.5, 16, 0], max: [9.5, 16.5, 3]}   # closes the second leg behind the goal
dynamic:
  - cylinder: {radius: 0.3, height: 1.8}
    path: [[7.5, 11], [7.5, 2]]
    speed: 1.0
    mode: once
    trigger: {uav_x_greater: 5.0}
    start_delay: 0.0
randomize: {speed_jitter: 0.2, phase_jitter: 1.0, seed_offset: 1000}
