# Field boundary evaluation (issue 6): a neighbouring field 3 m beyond our opponent goal line
# (front), its goal in view right behind ours. Our robot walks towards our goal with a head sweep.
# Format: sim/README.md.
name: neighbour_front_goal
description: neighbouring field 3 m beyond the own goal, its goal visible behind ours
seed: 11
duration_s: 20
neighbour: {side: front, gap_m: 3.0, barrier: false}
lighting: {brightness: 1.0, variation: 0.05, period_s: 10, noise_sigma: 2.0}
robot:
  path:
    - {t: 0, x: 0.5, y: 0.5, theta: 0.0}
    - {t: 20, x: 2.5, y: -0.5, theta: 0.0}
  head: {yaw_offset_rad: 0.0, yaw_amplitude_rad: 0.8, yaw_period_s: 6, pitch_rad: 0.0}
  sway_rad: 0.01
robots:
  - {id: 1, jersey: blue, arms: down, path: [{t: 0, x: 4.0, y: 0.2, theta: 3.14}]}
ball:
  path:
    - {t: 0, x: 3.0, y: 0.0}
