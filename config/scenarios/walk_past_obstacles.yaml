# Our robot walks the length of its half past three standing robots (one each side, one ahead
# slightly off the path) with head sweeps, torso sway and motion blur: obstacles pass through
# both cameras and both sonar cones. Format: sim/README.md.
name: walk_past_obstacles
description: walking 7 m past three robots, head sweep, sway, motion blur
seed: 5
duration_s: 35
motion_blur: true
exposure_s: 0.01
lighting: {brightness: 1.0, variation: 0.1, period_s: 10, noise_sigma: 2.0}
robot:
  path:
    - {t: 0, x: -3.5, y: 0.0, theta: 0.0}
    - {t: 35, x: 3.5, y: 0.0, theta: 0.0}
  head: {yaw_amplitude_rad: 0.7, yaw_period_s: 4, pitch_rad: 0.15}
  sway_rad: 0.02
robots:
  - {id: 1, jersey: red, arms: down, path: [{t: 0, x: -1.5, y: 0.45, theta: 3.14}]}
  - {id: 2, jersey: blue, arms: back, path: [{t: 0, x: 0.0, y: -0.5, theta: 1.57}]}
  - {id: 3, jersey: red, arms: forward, path: [{t: 0, x: 1.5, y: 0.4, theta: 3.14}]}
ball:
  path:
    - {t: 0, x: 2.5, y: -0.3}
