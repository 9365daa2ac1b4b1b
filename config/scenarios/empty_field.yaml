# An empty SPL field: our robot stands in its own half and sweeps its head. No other robots;
# the ball on the centre mark; orange boards and a crowd beyond the carpet. Format: sim/README.md.
name: empty_field
description: empty field, head sweep, boards and crowd around the carpet
seed: 1
duration_s: 30
venue: {margin_m: 4.0, height_m: 5.0, crowd: true}
lighting: {brightness: 1.0, variation: 0.05, period_s: 10, noise_sigma: 2.0}
robot:
  path:
    - {t: 0, x: -2.0, y: 0.0, theta: 0.0}
  head: {yaw_amplitude_rad: 0.8, yaw_period_s: 6, pitch_rad: 0.1}
ball:
  path:
    - {t: 0, x: 0.0, y: 0.0}
boards:
  - {x: 0.0, y: 4.3, theta: -1.5708, width: 3.0, height: 0.6, colour: orange}
  - {x: 0.0, y: -4.3, theta: 1.5708, width: 3.0, height: 0.6, colour: orange}
  - {x: 5.8, y: 2.0, theta: 3.1416, width: 2.0, height: 0.5, colour: orange}
