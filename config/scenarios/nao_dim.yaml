# A dim hall: gain 0.45 of the normal light, strong sensor noise and JPEG-like blocks, a warm white
# balance; NAOs near and far. Format: sim/README.md.
name: nao_dim
description: "look: dim (gain 0.45), noise sigma 5, jpeg blocks, warm white balance, nao robots"
seed: 22
duration_s: 20
lighting: {brightness: 0.45, variation: 0.05, period_s: 9, noise_sigma: 5.0, white_balance_u: -4, white_balance_v: 5}
look:
  robots: nao
  carpet: {stripe_m: 0.75, stripe_contrast: 0.06, texture: 0.08}
  line_wear: 0.3
  light: {azimuth_deg: 60, elevation_deg: 75, shadows: 0.3, self_shadow: 0.4}
  jpeg: {step: 5}
  walls: [120, 115, 110]
  people: 12
  furniture: true
robot:
  path: [{t: 0, x: -3.0, y: 0.5, theta: 0.0}, {t: 20, x: -1.0, y: 0.5, theta: 0.0}]
  head: {yaw_amplitude_rad: 0.9, yaw_period_s: 5, pitch_rad: 0.12}
  sway_rad: 0.015
robots:
  - {id: 1, jersey: black, arms: down, path: [{t: 0, x: -1.5, y: 1.2, theta: 3.0}]}
  - {id: 2, jersey: red, arms: back, path: [{t: 0, x: -0.6, y: -0.6, theta: 2.5}]}
  - {id: 3, jersey: black, arms: forward, path: [{t: 0, x: 0.8, y: 1.0, theta: 3.1}, {t: 20, x: 0.0, y: 0.0, theta: 3.1}]}
  - {id: 4, jersey: red, arms: down, path: [{t: 0, x: 2.0, y: -1.0, theta: 2.8}]}
ball: {path: [{t: 0, x: 0.0, y: 0.0}]}
