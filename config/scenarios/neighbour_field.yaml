# A neighbouring field 3 m away on the left, without a barrier (allowed from 3 m, DESIGN §6),
# with its own lines and goals in view: the field boundary must stop at our carpet's edge.
# Our robot stands near the left side line looking across to the other field. Format: sim/README.md.
name: neighbour_field
description: neighbouring field 3 m to the left, no barrier, its goals visible
seed: 3
duration_s: 30
neighbour: {side: left, gap_m: 3.0, barrier: false}
lighting: {brightness: 1.0, variation: 0.05, period_s: 12, noise_sigma: 2.0}
robot:
  path:
    - {t: 0, x: 2.0, y: 1.5, theta: 1.2}
  head: {yaw_offset_rad: 0.0, yaw_amplitude_rad: 0.9, yaw_period_s: 8, pitch_rad: 0.05}
robots:
  - {id: 1, jersey: red, arms: down, path: [{t: 0, x: 2.6, y: 2.6, theta: -2.0}]}
ball:
  path:
    - {t: 0, x: 1.0, y: 2.0}
boards:
  - {x: -3.0, y: 4.0, theta: -1.5708, width: 2.0, height: 0.5, colour: orange}
