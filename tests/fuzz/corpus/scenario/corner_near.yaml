# corner_near — the paper's simple corner as the paper words it: the
# pedestrian starts "from behind the wall". The corridor of corner.yaml
# (unchanged; see its header): an L 3 m wide, turning left around the inner
# corner at (6, 1.5). The pedestrian waits at (6.6, 3.5) in the second leg,
# 0.6 m behind the inner wall and 2.1 m from its corner, hidden from the whole
# first leg except along rays that graze the corner; once the UAV's x exceeds
# 2.5 m it walks diagonally out of the second leg into the turn, to (8.4, 0)
# near the first leg's outer wall, at 1 m/s (±20 %, start up to 1 s late),
# across the UAV's way just as the UAV reaches the corner. It is seen from
# the first leg only by a camera looking left past the corner before the
# turn, from the outer side of the first leg (away from the inner wall): the
# vantage that observation-aware planning is meant to find.
name: corner_near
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
    path: [[6.6, 3.5], [8.4, 0.0]]
    speed: 1.0
    mode: once
    trigger: {uav_x_greater: 2.5}
    start_delay: 0.0
randomize: {speed_jitter: 0.2, phase_jitter: 1.0, seed_offset: 1100}
