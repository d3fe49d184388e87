# street_000 — generated (family:street/0/1)
name: street_000
bounds: [-3, -8.664, 38.227, 8.664]
start: [0, 0, 1.2]
goal: [33.227, 0, 1.2]
time_limit: 45
static:
  - box: {min: [-3, -8.164, 0], max: [27.312, -3.664, 12]}
  - box: {min: [29.827, -8.164, 0], max: [38.227, -3.664, 12]}
  - box: {min: [-3, 3.664, 0], max: [11.561, 8.164, 12]}
  - box: {min: [14.541, 3.664, 0], max: [38.227, 8.164, 12]}
  - box: {min: [1.873, -3.564, 0], max: [6.487, -1.564, 2.397]}
  - box: {min: [10.868, -3.564, 0], max: [15.103, -1.624, 2.508]}
  - box: {min: [20.843, -3.564, 0], max: [26.183, -1.696, 2.351]}
  - box: {min: [30.734, -3.564, 0], max: [35.093, -1.692, 2.436]}
  - box: {min: [1.595, 1.667, 0], max: [6.705, 3.564, 2.32]}
  - box: {min: [15.419, 1.697, 0], max: [19.975, 3.564, 2.636]}
  - box: {min: [23.51, 1.723, 0], max: [28.389, 3.564, 2.606]}
dynamic:
  - cylinder: {radius: 0.3, height: 1.8}
    path: [[7.704, 2.964], [7.749, -2.964]]
    speed: 1.27
    mode: pingpong
    trigger: {uav_x_greater: 0.963}
    start_delay: 0.33
  - cylinder: {radius: 0.3, height: 1.8}
    path: [[28.57, -7.364], [29.278, 2.964]]
    speed: 1.42
    mode: pingpong
    trigger: {uav_x_greater: 23.31}
    start_delay: 0.49
  - cylinder: {radius: 0.3, height: 1.8}
    path: [[7.39, 2.964], [7.603, -2.964]]
    speed: 1.41
    mode: pingpong
    trigger: {uav_x_greater: 1.826}
    start_delay: 1
randomize: {speed_jitter: 0.2, phase_jitter: 1, seed_offset: 12000}
