# forest_000 — generated (family:forest/0/1)
name: forest_000
bounds: [-2, -9.038, 37.339, 9.038]
start: [0, 0, 1.2]
goal: [35.339, 0, 1.2]
time_limit: 48
static:
  - cylinder: {center: [11.188, 5.038], radius: 0.4, height: 5}
  - cylinder: {center: [26.703, -5.038], radius: 0.4, height: 5}
  - cylinder: {center: [32.434, 0.987], radius: 0.235, height: 5}
  - cylinder: {center: [33.03, -5.222], radius: 0.238, height: 5}
  - cylinder: {center: [29.972, -5.46], radius: 0.293, height: 5}
  - cylinder: {center: [10.495, -5.242], radius: 0.218, height: 5}
  - cylinder: {center: [2.322, 5.281], radius: 0.37, height: 5}
  - cylinder: {center: [23.67, 4.582], radius: 0.376, height: 5}
  - cylinder: {center: [23.732, 0.065], radius: 0.348, height: 5}
  - cylinder: {center: [17.566, -5.672], radius: 0.288, height: 5}
  - cylinder: {center: [11.353, -3.456], radius: 0.204, height: 5}
  - cylinder: {center: [13.958, -2.584], radius: 0.35, height: 5}
  - cylinder: {center: [32.474, -1.519], radius: 0.205, height: 5}
  - cylinder: {center: [14.639, -5.487], radius: 0.307, height: 5}
  - cylinder: {center: [21.592, -2.617], radius: 0.29, height: 5}
  - cylinder: {center: [14.263, -0.479], radius: 0.215, height: 5}
  - cylinder: {center: [20.185, -0.109], radius: 0.249, height: 5}
  - cylinder: {center: [25.456, -2.539], radius: 0.353, height: 5}
  - cylinder: {center: [20.402, -5.094], radius: 0.364, height: 5}
  - cylinder: {center: [4.766, -1.802], radius: 0.282, height: 5}
  - cylinder: {center: [1.969, 1.965], radius: 0.369, height: 5}
  - cylinder: {center: [21.528, 6.951], radius: 0.227, height: 5}
  - cylinder: {center: [1.58, -4.032], radius: 0.308, height: 5}
  - cylinder: {center: [2.998, -0.831], radius: 0.306, height: 5}
  - cylinder: {center: [32.854, 5.071], radius: 0.316, height: 5}
  - cylinder: {center: [16.098, 6.621], radius: 0.4, height: 5}
  - cylinder: {center: [22.036, -7.589], radius: 0.337, height: 5}
  - cylinder: {center: [27.442, 3.572], radius: 0.263, height: 5}
  - cylinder: {center: [8.866, -3.951], radius: 0.257, height: 5}
  - cylinder: {center: [22.311, -4.81], radius: 0.251, height: 5}
  - cylinder: {center: [5.807, -4.666], radius: 0.222, height: 5}
  - cylinder: {center: [29.431, 6.362], radius: 0.319, height: 5}
  - cylinder: {center: [31.825, 3.033], radius: 0.35, height: 5}
  - cylinder: {center: [18.642, -1.946], radius: 0.316, height: 5}
  - cylinder: {center: [19.773, 4.575], radius: 0.262, height: 5}
  - cylinder: {center: [10.506, 0.521], radius: 0.387, height: 5}
  - cylinder: {center: [5, 4.804], radius: 0.251, height: 5}
  - cylinder: {center: [25.234, -6.565], radius: 0.213, height: 5}
dynamic:
  - cylinder: {radius: 0.3, height: 1.8}
    path: [[12.188, 6.038], [12.662, -6.038]]
    speed: 1.41
    mode: pingpong
    trigger: {uav_x_greater: 5.674}
    start_delay: 0
  - cylinder: {radius: 0.3, height: 1.8}
    path: [[27.703, -6.038], [30.407, 6.038]]
    speed: 0.84
    mode: pingpong
    trigger: {uav_x_greater: 19.506}
    start_delay: 0
randomize: {speed_jitter: 0.2, phase_jitter: 1, seed_offset: 14000}
