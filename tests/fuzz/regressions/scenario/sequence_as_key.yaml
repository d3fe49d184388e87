# museum — an indoor maze, 30 m × 20 m inside, 3 m walls (0.3 m thick).
# Three rooms south (A: start, B, C) and three north (D, E, F: goal) of a
# 3.5 m east–west corridor (y in [7.3, 10.8]); a 3.5 m north–south corridor
# (x in [21.3, 24.8]) branches off it between rooms E and F. Doorways 1.4 m
# wide; display cases 1 × 2 m, 2.6 m high, in every room. The rooms open
# only onto the corridors. The UAV starts at the west end of the corridor;
# its way to the goal (room F, north-east corner) is east along the
# corridor, left into the side corridor, right through the door into F.
# (Starting inside room A made every method spend the trial exploring: with
# unknown space free, the guide path tried the unseen part of a wall behind
# a display case first.)
# The pedestrians (pingpong, triggered by the UAV's position) cross the
# UAV's way from door to door, hidden by the walls until they step out: a
# camera looking down the corridor sees a doorway's occupant only when it
# is already in the corridor, while one looking into the doorways ahead sees
# it in the room. 0 and 1 cross the main corridor (room B ↔ room E), 2 steps
# out of room E's side door 2 m into the side corridor and goes back, 3 walks
# inside room F past the door the UAV comes in by. (An earlier version had pedestrians
# walking head-on along 2.7 m corridors, or back and forth between a door
# and the far wall, filling the corridor: no planner could pass them, so
# the scenario measured dodging in a pipe, not observation.)
name: museum
bounds: [-1, -1, 31, 21]
start: [1.2, 9.05, 1.2]
goal: [28.5, 18.5, 1.2]
time_limit: 60
static:
  # outer walls
  - box: {min: [-0.3, -0.3, 0], max: [30.3, 0, 3]}
  - box: {min: [-0.3, 20, 0], max: [30.3, 20.3, 3]}
  - box: {min: [-0.3, 0, 0], max: [0, 20, 3]}
  - box: {min: [30, 0, 0], max: [30.3, 20, 3]}
  # south wall of the corridor (y in [7, 7.3]); doors at x in [5, 6.4] (A),
  # [12, 13.4] and [16, 17.4] (B) and [26, 27.4] (C)
  - box: {min: [0, 7, 0], max: [5, 7.3, 3]}
  - box: {min: [6.4, 7, 0], max: [12, 7.3, 3]}
  - box: {min: [13.4, 7, 0], max: [16, 7.3, 3]}
  - box: {min: [17.4, 7, 0], max: [26, 7.3, 3]}
  - box: {min: [27.4, 7, 0], max: [30, 7.3, 3]}
  # north wall of the corridor (y in [10.8, 11.1]); doors at x in [2, 3.4] (D),
  # [12, 13.4] (E west) and [16, 17.4] (E east); open at x in [21.3, 24.8]
  # into the side corridor
  - box: {min: [0, 10.8, 0], max: [2, 11.1, 3]}
  - box: {min: [3.4, 10.8, 0], max: [12, 11.1, 3]}
  - box: {min: [13.4, 10.8, 0], max: [16, 11.1, 3]}
  - box: {min: [17.4, 10.8, 0], max: [21.3, 11.1, 3]}
  - box: {min: [24.8, 10.8, 0], max: [30, 11.1, 3]}
  # A | B and B | C: closed
  - box: {min: [9, 0, 0], max: [9.3, 7, 3]}
  - box: {min: [20, 0, 0], max: [20.3, 7, 3]}
  # D | E at x in [11, 11.3], door y in [15, 16.4]
  - box: {min: [11, 11.1, 0], max: [11.3, 15, 3]}
  - box: {min: [11, 16.4, 0], max: [11.3, 20, 3]}
  # E | side corridor at x in [21, 21.3], door y in [13.5, 14.9]
  - box: {min: [21, 11.1, 0], max: [21.3, 13.5, 3]}
  - box: {min: [21, 14.9, 0], max: [21.3, 20, 3]}
  # side corridor | F at x in [24.8, 25.1], door y in [16, 17.4]
  - box: {min: [24.8, 11.1, 0], max: [25.1, 16, 3]}
  - box: {min: [24.8, 17.4, 0], max: [25.1, 20, 3]}
  # display cases: room A (off the way to its door)
  - box: {min: [2.3, 4.6, 0], max: [3.3, 6.2, 2.6]}
  - box: {min: [6.8, 0.8, 0], max: [7.8, 2.8, 2.6]}
  # room B
  - box: {min: [11, 2.5, 0], max: [13, 3.5, 2.6]}
  - box: {min: [16, 3, 0], max: [18, 4, 2.6]}
  # room C
  - box: {min: [23, 3, 0], max: [25, 4, 2.6]}
  - box: {min: [27, 1, 0], max:, [28, 3, 2.6]}
  # room D
  - box: {min: [4, 13, 0], max: [5, 15, 2.6]}
  - box: {min: [7, 16, 0], max: [8, 18, 2.6]}
  # room E
  - box: {min: [14.5, 13, 0], max: [15.5, 15, 2.6]}
  - box: {min: [17.5, 16, 0], max: [18.5, 18, 2.6]}
  - box: {min: [13, 17.5, 0], max: [15, 18.5, 2.6]}
  # room F
  - box: {min: [27, 12.5, 0], max: [28, 14.5, 2.6]}
  - box: {m�n: [28.5, 14.5, 0], max: [29.5, 16, 2.6]}
dynamic:
  # 0: across the corridor, from room B's west door to room E's west door
  - cylinder: {radius: 0.3, height: 1.8}
    path: [[12.7, 5.0], [12.7, 12.8]]
    speed: 1.1
    mode: pingpong
    trigger: {uav_x_greater: 6.5}
  # 1: across the corridor, from room E's east door to room B's east door
  - cylinder: {radius: 0.3, height: 1.8}
    path: [[16.7, 13.5], [16.7, 4.8]]
    speed: 1.1
    mode: pingpong
    trigger: {uav_x_greater: 11.0}
  # 2: out of room E's side door into the side corridor (2 m) and back
  - cylinder: {radius: 0.3, height: 1.8}
    path: [[19.5, 14.2], [23.3, 14.2]]
    speed: 1.1
    mode: pingpong
    trigger: {uav_x_greater: 18.0}
  # 3: inside room F, along its west wall past the door the UAV comes in by
  - cylinder: {radius: 0.3, height: 1.8}
    path: [[26.0, 12.0], [26.0, 19.2]]
    speed: 1.0
    mode: pingpong
    trigger: {uav_y_greater: 11.5}
randomize: {speed_jitter: 0.2, phase_jitter: 1.0, seed_offset: 3000}
