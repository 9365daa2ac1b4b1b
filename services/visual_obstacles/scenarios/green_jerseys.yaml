# Robots in green jerseys (classified as field green) and with arms behind the back, 1-4 m away,
# for naostack-eval-obstacles (issue 7: "robots with green jerseys and robots with arms behind
# the back are in the test scenes"). Format: sim/README.md (config/scenarios/).
name: green_jerseys
description: green jerseys and arms behind the back at 1-4 m, head sweep
seed: 11
duration_s: 20
lighting: {brightness: 1.0, variation: 0.05, period_s: 10, noise_sigma: 2.0}
robot:
  path:
    - {t: 0, x: -3.0, y: 0.0, theta: 0.0}
  head: {yaw_amplitude_rad: 0.7, yaw_period_s: 8, pitch_rad: 0.05}
robots:
  - {id: 1, jersey: green, arms: down, path: [{t: 0, x: -1.8, y: 0.3, theta: 3.14}]}
  - {id: 2, jersey: green, arms: back, path: [{t: 0, x: -0.8, y: -0.9, theta: 2.6}]}
  - {id: 3, jersey: green, arms: wide, path: [{t: 0, x: 0.2, y: 1.2, theta: -2.8}]}
  - {id: 4, jersey: blue, arms: back, path: [{t: 0, x: -1.0, y: 1.6, theta: 3.0}]}
  - {id: 5, jersey: green, arms: forward, path: [{t: 0, x: 0.6, y: -0.4, theta: 3.1}]}
ball:
  path:
    - {t: 0, x: -1.0, y: 0.0}
