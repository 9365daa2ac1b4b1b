# Low sun: long hard shadows of robots and of the people at the side line reach across the carpet
# and its edge, sun patches beside them; the field boundary under shadows. Format: sim/README.md.
name: nao_sun_shadows
description: "look: low sun (25 deg), long shadows of robots and people over the edge, sun patches"
seed: 23
duration_s: 20
lighting: {brightness: 1.0, variation: 0.0, period_s: 10, noise_sigma: 2.5}
look:
  robots: nao
  carpet: {stripe_m: 0.75, stripe_contrast: 0.06, texture: 0.08}
  line_wear: 0.2
  light: {azimuth_deg: 100, elevation_deg: 25, shadows: 0.55, self_shadow: 0.5}
  sun:
    - {x: -2.0, y: -1.5, theta: 1.2, length: 4.0, width: 1.2, gain: 0.6}
  walls: [210, 205, 195]
  people: 14
robot:
  path: [{t: 0, x: -2.0, y: 1.0, theta: 1.3}, {t: 20, x: 0.5, y: 1.0, theta: 1.6}]
  head: {yaw_amplitude_rad: 1.0, yaw_period_s: 6, pitch_rad: 0.1}
  sway_rad: 0.015
robots:
  - {id: 1, jersey: blue, arms: down, path: [{t: 0, x: -1.6, y: 2.4, theta: -1.6}]}
  - {id: 2, jersey: red, arms: back, path: [{t: 0, x: -0.5, y: 2.0, theta: -1.2}, {t: 20, x: 0.8, y: 2.2, theta: -1.2}]}
  - {id: 3, jersey: blue, arms: wide, path: [{t: 0, x: 0.8, y: 3.0, theta: -2.0}]}
  - {id: 4, jersey: red, arms: forward, path: [{t: 0, x: -2.8, y: 2.8, theta: -1.0}]}
ball: {path: [{t: 0, x: -1.0, y: 2.0}]}
