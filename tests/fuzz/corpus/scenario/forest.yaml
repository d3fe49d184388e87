# forest — 52 trees (cylinders, radius 0.2–0.4 m, 5 m tall) at pseudo-random
# positions in x in [1.5, 28.5], y in [-6.6, 6.6] (generated once with a
# fixed seed: ≥ 1.3 m free between trunks, ≥ 1.8 m from start and goal, and
# clear of the four crossing lines), flight from [0, 0] to [30, 0].
# Four pedestrians cross the flight line pingpong at x = 6.5, 12.5, 18.5 and
# 24.5 (alternately from the south and the north), each triggered ~8 m
# before its crossing (the first at take-off). Each starts 6 m off the line, 45° to the side of the
# approaching UAV — outside a forward-fixed camera's 87° field of view — and
# a trunk placed on that sight line ([c − 1, ±5]) hides it from a camera
# that does look; the trunks between them hide it intermittently as it
# walks in.
name: forest
bounds: [-2, -8, 32, 8]
start: [0, 0, 1.2]
goal: [30, 0, 1.2]
time_limit: 45
static:
  - cylinder: {center: [1.54, -6.16], radius: 0.24, height: 5}
  - cylinder: {center: [1.72, -1.39], radius: 0.38, height: 5}
  - cylinder: {center: [2.73, 3.52], radius: 0.38, height: 5}
  - cylinder: {center: [2.86, -3.99], radius: 0.25, height: 5}
  - cylinder: {center: [3.77, 6.23], radius: 0.22, height: 5}
  - cylinder: {center: [4.05, 1.15], radius: 0.32, height: 5}
  - cylinder: {center: [4.07, -1.12], radius: 0.34, height: 5}
  - cylinder: {center: [4.73, 4.58], radius: 0.25, height: 5}
  - cylinder: {center: [5.39, 2.87], radius: 0.21, height: 5}
  - cylinder: {center: [5.5, -5.0], radius: 0.4, height: 5}
  - cylinder: {center: [7.49, 3.01], radius: 0.28, height: 5}
  - cylinder: {center: [7.8, -4.97], radius: 0.32, height: 5}
  - cylinder: {center: [7.84, -2.63], radius: 0.28, height: 5}
  - cylinder: {center: [8.57, -0.63], radius: 0.34, height: 5}
  - cylinder: {center: [9.43, 5.73], radius: 0.25, height: 5}
  - cylinder: {center: [9.57, -5.64], radius: 0.26, height: 5}
  - cylinder: {center: [9.73, 2.11], radius: 0.27, height: 5}
  - cylinder: {center: [10.54, -3.54], radius: 0.34, height: 5}
  - cylinder: {center: [11.06, -1.49], radius: 0.3, height: 5}
  - cylinder: {center: [11.5, 5.0], radius: 0.4, height: 5}
  - cylinder: {center: [13.55, -4.97], radius: 0.3, height: 5}
  - cylinder: {center: [13.68, 5.98], radius: 0.35, height: 5}
  - cylinder: {center: [13.75, 1.61], radius: 0.32, height: 5}
  - cylinder: {center: [14.73, -2.92], radius: 0.26, height: 5}
  - cylinder: {center: [14.92, -0.32], radius: 0.3, height: 5}
  - cylinder: {center: [15.53, 4.55], radius: 0.27, height: 5}
  - cylinder: {center: [15.54, -5.89], radius: 0.28, height: 5}
  - cylinder: {center: [16.16, 6.47], radius: 0.31, height: 5}
  - cylinder: {center: [16.93, -2.43], radius: 0.27, height: 5}
  - cylinder: {center: [16.98, 2.47], radius: 0.32, height: 5}
  - cylinder: {center: [17.47, 4.42], radius: 0.31, height: 5}
  - cylinder: {center: [17.5, -5.0], radius: 0.4, height: 5}
  - cylinder: {center: [19.47, -0.5], radius: 0.21, height: 5}
  - cylinder: {center: [20.17, -4.15], radius: 0.26, height: 5}
  - cylinder: {center: [20.27, 4.58], radius: 0.21, height: 5}
  - cylinder: {center: [21.11, 2.67], radius: 0.4, height: 5}
  - cylinder: {center: [21.21, -1.66], radius: 0.39, height: 5}
  - cylinder: {center: [21.43, -6.32], radius: 0.39, height: 5}
  - cylinder: {center: [22.42, 0.49], radius: 0.39, height: 5}
  - cylinder: {center: [22.83, -4.48], radius: 0.34, height: 5}
  - cylinder: {center: [23.38, -1.65], radius: 0.38, height: 5}
  - cylinder: {center: [23.42, 2.82], radius: 0.34, height: 5}
  - cylinder: {center: [23.5, 5.0], radius: 0.4, height: 5}
  - cylinder: {center: [25.49, -0.15], radius: 0.25, height: 5}
  - cylinder: {center: [25.55, 3.21], radius: 0.37, height: 5}
  - cylinder: {center: [25.83, -4.96], radius: 0.21, height: 5}
  - cylinder: {center: [26.13, -2.19], radius: 0.31, height: 5}
  - cylinder: {center: [26.79, 5.57], radius: 0.39, height: 5}
  - cylinder: {center: [27.02, 0.94], radius: 0.27, height: 5}
  - cylinder: {center: [27.51, -5.92], radius: 0.29, height: 5}
  - cylinder: {center: [27.78, 3.19], radius: 0.27, height: 5}
  - cylinder: {center: [28.29, -2.41], radius: 0.26, height: 5}
dynamic:
  - cylinder: {radius: 0.3, height: 1.8}
    path: [[6.5, -6], [6.5, 6]]
    speed: 1.2
    mode: pingpong
    trigger: {uav_x_greater: 0.5}
  - cylinder: {radius: 0.3, height: 1.8}
    path: [[12.5, 6], [12.5, -6]]
    speed: 1.2
    mode: pingpong
    trigger: {uav_x_greater: 4.0}
  - cylinder: {radius: 0.3, height: 1.8}
    path: [[18.5, -6], [18.5, 6]]
    speed: 1.3
    mode: pingpong
    trigger: {uav_x_greater: 10.0}
  - cylinder: {radius: 0.3, height: 1.8}
    path: [[24.5, 6], [24.5, -6]]
    speed: 1.3
    mode: pingpong
    trigger: {uav_x_greater: 16.0}
randomize: {speed_jitter: 0.2, phase_jitter: 1.0, seed_offset: 4000}
