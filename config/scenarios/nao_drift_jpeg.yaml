# The camera drifting while our robot walks with motion blur: exposure hunting (+-30 %), white
# balance wandering (+-12 DN), JPEG-like blocks, the walk_past_obstacles path. Format: sim/README.md.
name: nao_drift_jpeg
description: "look: exposure drift 0.3, white balance drift 12 DN, jpeg blocks (step 5), motion blur, walking"
seed: 25
duration_s: 35
motion_blur: true
exposure_s: 0.01
lighting: {brightness: 1.0, variation: 0.0, period_s: 10, noise_sigma: 2.5}
look:
  robots: nao
  carpet: {stripe_m: 0.75, stripe_contrast: 0.06, texture: 0.08}
  line_wear: 0.25
  light: {azimuth_deg: 30, elevation_deg: 70, shadows: 0.35, self_shadow: 0.4}
  exposure_drift: {amplitude: 0.3, period_s: 5}
  white_balance_drift: {amplitude: 12, period_s: 7}
  jpeg: {step: 5}
  walls: [225, 225, 220]
  people: 8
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
ball: {path: [{t: 0, x: 2.5, y: -0.3}]}
