# Field boundary evaluation (issue 6): walking along our left side line with the head turned
# towards the neighbouring field 3 m to the left (no barrier), a robot standing in between.
# Format: sim/README.md.
name: neighbour_walk_side
description: walking along the side line, head towards the neighbouring field on the left
seed: 12
duration_s: 25
neighbour: {side: left, gap_m: 3.0, barrier: false}
lighting: {brightness: 1.0, variation: 0.1, period_s: 8, noise_sigma: 2.5}
robot:
  path:
    - {t: 0, x: -3.5, y: 2.2, theta: 0.0}
    - {t: 25, x: 3.5, y: 2.2, theta: 0.0}
  head: {yaw_offset_rad: 0.9, yaw_amplitude_rad: 0.6, yaw_period_s: 5, pitch_rad: 0.1}
  sway_rad: 0.02
robots:
  - {id: 1, jersey: red, arms: down, path: [{t: 0, x: 0.0, y: 2.8, theta: -1.57}]}
ball:
  path:
    - {t: 0, x: 1.0, y: 2.5}
