# Robots close enough to span both cameras (feet in the lower image, body and head in the upper):
# 0.35 to 0.7 m in front of our robot. Format: sim/README.md.
name: close_obstacles
description: obstacles 0.35-0.7 m away, spanning upper and lower camera
seed: 4
duration_s: 20
lighting: {brightness: 1.0, variation: 0.0, period_s: 10, noise_sigma: 2.0}
robot:
  path:
    - {t: 0, x: 0.0, y: 0.0, theta: 0.0}
  head: {yaw_amplitude_rad: 0.5, yaw_period_s: 6, pitch_rad: 0.0}
robots:
  - {id: 1, jersey: red, arms: down, path: [{t: 0, x: 0.45, y: 0.0, theta: 3.14}]}
  - {id: 2, jersey: blue, arms: back, path: [{t: 0, x: 0.6, y: 0.45, theta: 3.0}]}
  - {id: 3, jersey: red, arms: wide, path: [{t: 0, x: 0.7, y: -0.5, theta: -3.0}]}
ball:
  path:
    - {t: 0, x: 1.5, y: 0.0}
