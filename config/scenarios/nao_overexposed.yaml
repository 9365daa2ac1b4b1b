# An over-exposed hall: the camera's gain far too high (white walls and shells clip, the carpet's
# green pales), sun through a window on the carpet, the exposure hunting; NAOs of both teams, some
# walking towards us. Format: sim/README.md.
name: nao_overexposed
description: "look: over-exposed (gain 1.6), sun patches, exposure drift, white walls, nao robots"
seed: 21
duration_s: 20
lighting: {brightness: 1.6, variation: 0.0, period_s: 10, noise_sigma: 2.0}
look:
  robots: nao
  carpet: {stripe_m: 0.75, stripe_contrast: 0.05, texture: 0.06}
  line_wear: 0.15
  light: {azimuth_deg: 120, elevation_deg: 45, shadows: 0.4, self_shadow: 0.3}
  sun:
    - {x: -1.5, y: 1.8, theta: 0.4, length: 3.0, width: 1.0, gain: 0.5}
    - {x: 0.8, y: 2.4, theta: 0.4, length: 3.0, width: 1.0, gain: 0.5}
  exposure_drift: {amplitude: 0.12, period_s: 6}
  walls: white
  people: 10
robot:
  path: [{t: 0, x: -2.5, y: 0.0, theta: 0.3}]
  head: {yaw_amplitude_rad: 0.9, yaw_period_s: 6, pitch_rad: 0.1}
robots:
  - {id: 1, jersey: red, arms: down, path: [{t: 0, x: -0.5, y: 1.8, theta: -2.5}, {t: 20, x: -1.5, y: 0.9, theta: -2.5}]}
  - {id: 2, jersey: blue, arms: back, path: [{t: 0, x: -1.2, y: -0.8, theta: 2.8}]}
  - {id: 3, jersey: red, arms: forward, path: [{t: 0, x: 0.5, y: 0.5, theta: 3.0}, {t: 20, x: -0.8, y: 0.4, theta: 3.0}]}
  - {id: 4, jersey: blue, arms: wide, path: [{t: 0, x: 1.5, y: 2.0, theta: -2.0}]}
ball: {path: [{t: 0, x: -1.0, y: 0.5}]}
