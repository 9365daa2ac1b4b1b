# Fallen robots (on the front, the back, the side) and walking ones close to ours, 0.5-2 m away:
# the shapes of the NAO in all its poses. Format: sim/README.md.
name: nao_fallen_walking
description: "look: nao robots fallen (front, back, side) and walking, 0.5-2 m away"
seed: 24
duration_s: 20
lighting: {brightness: 1.0, variation: 0.05, period_s: 8, noise_sigma: 2.5}
look:
  robots: nao
  carpet: {stripe_m: 0.75, stripe_contrast: 0.06, texture: 0.08}
  line_wear: 0.2
  light: {azimuth_deg: 200, elevation_deg: 65, shadows: 0.35, self_shadow: 0.4}
  walls: [225, 225, 220]
  people: 10
robot:
  path: [{t: 0, x: -1.5, y: 0.0, theta: 0.0}]
  head: {yaw_amplitude_rad: 0.8, yaw_period_s: 5, pitch_rad: 0.2}
robots:
  - {id: 1, jersey: red, arms: down, pose: fallen_front, path: [{t: 0, x: -0.7, y: 0.3, theta: 0.4}]}
  - {id: 2, jersey: blue, arms: down, pose: fallen_back, path: [{t: 0, x: -0.3, y: -0.7, theta: 2.0}]}
  - {id: 3, jersey: red, arms: wide, pose: fallen_side, path: [{t: 0, x: 0.3, y: 0.9, theta: -1.0}]}
  - {id: 4, jersey: blue, arms: down, path: [{t: 0, x: 0.5, y: -1.2, theta: 2.4}, {t: 20, x: -0.8, y: -0.2, theta: 2.4}]}
  - {id: 5, jersey: red, arms: back, path: [{t: 0, x: 0.2, y: 0.0, theta: 3.1}, {t: 10, x: -0.6, y: 0.0, theta: 3.1}, {t: 20, x: 0.2, y: 0.0, theta: 3.1}]}
ball: {path: [{t: 0, x: 0.5, y: 0.4}]}
