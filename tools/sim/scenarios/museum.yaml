# museum — an indoor maze, 30 m × 20 m inside, 3 m walls (0.3 m thick).
# Three rooms south (A: start, B, C) and three north (D, E, F: goal) of a
# 2.7 m east–west corridor (y in [7.3, 10]); a 2.7 m north–south corridor
# (x in [21.3, 24]) branches off it between rooms E and F. Doorways 1.4 m
# wide; display cases 1 × 2 m, 2.6 m high, in every room. The shortest way
# from the start (room A, south-west corner) to the goal (room F, north-east
# corner): door A→corridor, east along the corridor, left into the side
# corridor, right through the door into F.
# Pedestrians (pingpong, triggered by the UAV's position) meet it at the
# blind spots: 0 walks along the corridor past A's door as the UAV leaves A
# (a doorway shows the corridor only straight ahead); 1 comes out of room E
# through its door into the corridor; 2 walks down the side corridor toward
# the junction, hidden by the corridor walls until the UAV reaches the
# junction; 3 walks from room F through its door into the side corridor.
name: museum
bounds: [-1, -1, 31, 21]
start: [1.5, 1.5, 1.2]
goal: [28.5, 18.5, 1.2]
time_limit: 60
static:
  # outer walls
  - box: {min: [-0.3, -0.3, 0], max: [30.3, 0, 3]}
  - box: {min: [-0.3, 20, 0], max: [30.3, 20.3, 3]}
  - box: {min: [-0.3, 0, 0], max: [0, 20, 3]}
  - box: {min: [30, 0, 0], max: [30.3, 20, 3]}
  # south wall of the corridor (y in [7, 7.3]); doors at x in [5, 6.4] (A) and [24, 25.4] (C)
  - box: {min: [0, 7, 0], max: [5, 7.3, 3]}
  - box: {min: [6.4, 7, 0], max: [24, 7.3, 3]}
  - box: {min: [25.4, 7, 0], max: [30, 7.3, 3]}
  # north wall of the corridor (y in [10, 10.3]); doors at x in [2, 3.4] (D) and
  # [16, 17.4] (E); open at x in [21.3, 24] into the side corridor
  - box: {min: [0, 10, 0], max: [2, 10.3, 3]}
  - box: {min: [3.4, 10, 0], max: [16, 10.3, 3]}
  - box: {min: [17.4, 10, 0], max: [21.3, 10.3, 3]}
  - box: {min: [24, 10, 0], max: [30, 10.3, 3]}
  # A | B at x in [9, 9.3], door y in [2.5, 3.9]
  - box: {min: [9, 0, 0], max: [9.3, 2.5, 3]}
  - box: {min: [9, 3.9, 0], max: [9.3, 7, 3]}
  # B | C at x in [20, 20.3], door y in [4, 5.4]
  - box: {min: [20, 0, 0], max: [20.3, 4, 3]}
  - box: {min: [20, 5.4, 0], max: [20.3, 7, 3]}
  # D | E at x in [11, 11.3], door y in [15, 16.4]
  - box: {min: [11, 10.3, 0], max: [11.3, 15, 3]}
  - box: {min: [11, 16.4, 0], max: [11.3, 20, 3]}
  # E | side corridor at x in [21, 21.3], door y in [13, 14.4]
  - box: {min: [21, 10.3, 0], max: [21.3, 13, 3]}
  - box: {min: [21, 14.4, 0], max: [21.3, 20, 3]}
  # side corridor | F at x in [24, 24.3], door y in [16, 17.4]
  - box: {min: [24, 10.3, 0], max: [24.3, 16, 3]}
  - box: {min: [24, 17.4, 0], max: [24.3, 20, 3]}
  # display cases: room A
  - box: {min: [3, 3, 0], max: [4, 5, 2.6]}
  - box: {min: [6.5, 1.5, 0], max: [7.5, 3.5, 2.6]}
  # room B
  - box: {min: [12, 3, 0], max: [14, 4, 2.6]}
  - box: {min: [16, 3, 0], max: [18, 4, 2.6]}
  # room C
  - box: {min: [23, 3, 0], max: [25, 4, 2.6]}
  - box: {min: [27, 1, 0], max: [28, 3, 2.6]}
  # room D
  - box: {min: [4, 13, 0], max: [5, 15, 2.6]}
  - box: {min: [7, 16, 0], max: [8, 18, 2.6]}
  # room E
  - box: {min: [14, 12.5, 0], max: [15, 14.5, 2.6]}
  - box: {min: [17, 16, 0], max: [18, 18, 2.6]}
  - box: {min: [13, 17.5, 0], max: [15, 18.5, 2.6]}
  # room F
  - box: {min: [26, 12, 0], max: [27, 14, 2.6]}
  - box: {min: [28, 14, 0], max: [29, 16, 2.6]}
dynamic:
  # 0: along the corridor, past room A's door
  - cylinder: {radius: 0.3, height: 1.8}
    path: [[9.0, 8.65], [0.8, 8.65]]
    speed: 1.2
    mode: pingpong
    trigger: {uav_y_greater: 2.0}
  # 1: out of room E through its door, into the corridor
  - cylinder: {radius: 0.3, height: 1.8}
    path: [[16.7, 14.5], [16.7, 7.9]]
    speed: 1.1
    mode: pingpong
    trigger: {uav_x_greater: 6.5}
  # 2: down the side corridor to the junction
  - cylinder: {radius: 0.3, height: 1.8}
    path: [[22.65, 15.5], [22.65, 9.0]]
    speed: 1.2
    mode: pingpong
    trigger: {uav_x_greater: 10.0}
  # 3: from room F through its door into the side corridor
  - cylinder: {radius: 0.3, height: 1.8}
    path: [[27.5, 16.7], [22.0, 16.7]]
    speed: 1.1
    mode: pingpong
    trigger: {uav_x_greater: 20.0}
randomize: {speed_jitter: 0.2, phase_jitter: 1.0, seed_offset: 3000}
