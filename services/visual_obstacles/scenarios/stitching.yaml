# Robots 0.85-1.2 m ahead: feet in the lower image, which cuts them below the minimum obstacle
# height, body in the upper image, whose ground starts beyond them: only stitching (§2.2) finds
# them. For naostack-eval-obstacles. Format: sim/README.md (config/scenarios/).
name: stitching
description: robots at 0.85-1.2 m spanning both cameras, one walking towards us
seed: 12
duration_s: 16
lighting: {brightness: 1.0, variation: 0.0, period_s: 10, noise_sigma: 2.0}
robot:
  path:
    - {t: 0, x: 0.0, y: 0.0, theta: 0.0}
  head: {yaw_amplitude_rad: 0.6, yaw_period_s: 8, pitch_rad: 0.0}
robots:
  - {id: 1, jersey: red, arms: down, path: [{t: 0, x: 0.95, y: 0.0, theta: 3.14}]}
  - {id: 2, jersey: blue, arms: back, path: [{t: 0, x: 1.1, y: 0.55, theta: 3.0}]}
  - {id: 3, jersey: green, arms: down, path: [{t: 0, x: 1.0, y: -0.6, theta: -3.0}]}
  - {id: 4, jersey: red, arms: wide, path: [{t: 0, x: 2.5, y: 0.1, theta: 3.14}, {t: 16, x: 0.9, y: 0.1, theta: 3.14}]}
ball:
  path:
    - {t: 0, x: 2.0, y: -1.0}
