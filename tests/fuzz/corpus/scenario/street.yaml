# street — a straight 40 m street along +x, 8 m between building fronts
# (y = ±4, 12 m tall), two 2.5 m alleys on each side, and parked vans
# (4.5 × 1.9 × 2.4 m) along both kerbs (y in ±[2, 3.9]), leaving a 4 m lane.
# Four pedestrians cross pingpong between fixed points, each triggered by the
# UAV's x a few metres before its crossing:
#   0: steps out at x = 10 from behind the south van ending at x = 9.5;
#   1: steps out at x = 17 from behind the north van ending at x = 16.5;
#   2: walks out of the north alley at x = 22–24.5 (hidden by the fronts);
#   3: walks out of the south alley at x = 30–32.5.
# The vans are taller than the camera (1.2 m) and the pedestrians (1.8 m), so
# seen from the lane a pedestrian at the kerb just past a van is invisible
# until the UAV is nearly abreast; a forward-fixed camera (HFOV 87°) also
# misses the alley mouths until they are beside it.
name: street
bounds: [-3, -9, 43, 9]
start: [0, 0, 1.2]
goal: [40, 0, 1.2]
time_limit: 45
static:
  # building fronts, north side (y in [4, 8.5]); alleys at x in [8, 10.5] and [22, 24.5]
  - box: {min: [-3, 4, 0], max: [8, 8.5, 12]}
  - box: {min: [10.5, 4, 0], max: [22, 8.5, 12]}
  - box: {min: [24.5, 4, 0], max: [43, 8.5, 12]}
  # building fronts, south side (y in [-8.5, -4]); alleys at x in [14, 16.5] and [30, 32.5]
  - box: {min: [-3, -8.5, 0], max: [14, -4, 12]}
  - box: {min: [16.5, -8.5, 0], max: [30, -4, 12]}
  - box: {min: [32.5, -8.5, 0], max: [43, -4, 12]}
  # parked vans, north kerb
  - box: {min: [2, 2, 0], max: [6.5, 3.9, 2.4]}
  - box: {min: [12, 2, 0], max: [16.5, 3.9, 2.4]}
  - box: {min: [25.5, 2, 0], max: [30, 3.9, 2.4]}
  - box: {min: [34, 2, 0], max: [38.5, 3.9, 2.4]}
  # parked vans (and one truck), south kerb
  - box: {min: [5, -3.9, 0], max: [9.5, -2, 2.4]}
  - box: {min: [17.5, -3.9, 0], max: [22, -2, 2.4]}
  - box: {min: [24, -3.9, 0], max: [29.5, -2, 2.8]}
  - box: {min: [35, -3.9, 0], max: [39.5, -2, 2.4]}
dynamic:
  - cylinder: {radius: 0.3, height: 1.8}
    path: [[10, -3.3], [10, 3.3]]
    speed: 1.2
    mode: pingpong
    trigger: {uav_x_greater: 4.0}
  - cylinder: {radius: 0.3, height: 1.8}
    path: [[17, 3.3], [17, -3.3]]
    speed: 1.2
    mode: pingpong
    trigger: {uav_x_greater: 11.0}
  - cylinder: {radius: 0.3, height: 1.8}
    path: [[23.25, 7.5], [23.25, -3.3]]
    speed: 1.3
    mode: pingpong
    trigger: {uav_x_greater: 13.0}
  - cylinder: {radius: 0.3, height: 1.8}
    path: [[31.25, -7.5], [31.25, 3.3]]
    speed: 1.3
    mode: pingpong
    trigger: {uav_x_greater: 20.0}
randomize: {speed_jitter: 0.2, phase_jitter: 1.0, seed_offset: 2000}
