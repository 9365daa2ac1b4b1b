# Field boundary evaluation (issue 6): standing near our right corner, looking diagonally
# across to a neighbouring field 3.5 m to the right; its lines and goal beyond the gap.
# Format: sim/README.md.
name: neighbour_corner_right
description: near the right corner, neighbouring field 3.5 m to the right, diagonal view
seed: 13
duration_s: 20
neighbour: {side: right, gap_m: 3.5, barrier: false}
lighting: {brightness: 0.9, variation: 0.1, period_s: 7, noise_sigma: 2.0}
robot:
  path:
    - {t: 0, x: 2.5, y: -1.8, theta: -1.3}
  head: {yaw_offset_rad: 0.0, yaw_amplitude_rad: 1.0, yaw_period_s: 8, pitch_rad: 0.05}
ball:
  path:
    - {t: 0, x: 3.5, y: -2.5}
