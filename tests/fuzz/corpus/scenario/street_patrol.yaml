# street_patrol — the paper's street as the paper words it: "each human
# obstacle moves repeatedly between two fixed points". The street, vans and
# alleys of street.yaml (unchanged; see its header), and its four pedestrians
# on the same crossings, but patrolling pingpong from t = 0 with no trigger,
# so where each is when the UAV comes by depends on its speed and phase
# (speed ±20 %, start up to 1 s late), not on the UAV:
#   0: x = 10, south kerb (behind the van ending at x = 9.5) ↔ north kerb;
#      seen from the lane once it steps past the van, or between the vans;
#   1: x = 17, north kerb (behind the van ending at x = 16.5) ↔ south kerb;
#   2: x = 23.25, from inside the north alley (hidden by the building
#      fronts until it reaches the alley mouth at y = 4, or until the UAV
#      is abreast of the alley) to the south kerb and back;
#   3: x = 31.25, the same from the south alley.
# Each crossing takes 5–6 s one way, so a pedestrian may be anywhere on it
# when the UAV (≈ 2 m/s) arrives: sometimes in the open long before, and
# sometimes stepping out from behind a van or an alley wall at the last
# moment. Nothing here is tuned toward a method: every method flies the same
# seeds.
name: street_patrol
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
  - cylinder: {radius: 0.3, height: 1.8}
    path: [[17, 3.3], [17, -3.3]]
    speed: 1.2
    mode: pingpong
  - cylinder: {radius: 0.3, height: 1.8}
    path: [[23.25, 7.5], [23.25, -3.3]]
    speed: 1.3
    mode: pingpong
  - cylinder: {radius: 0.3, height: 1.8}
    path: [[31.25, -7.5], [31.25, 3.3]]
    speed: 1.3
    mode: pingpong
randomize: {speed_jitter: 0.2, phase_jitter: 1.0, seed_offset: 2100}
