# crowded_field's robots and path in the new look: NAO silhouettes (white and grey shells, jerseys
# of both teams, self-shadow), a mown carpet with stripes and texture, worn lines, soft shadows of
# the hall lamps, white walls, people and team benches beyond the border. Format: sim/README.md.
name: nao_crowded
description: "look: nao robots, mown carpet, line wear, lamp shadows, white walls, people, furniture"
seed: 2
duration_s: 30
lighting: {brightness: 1.0, variation: 0.05, period_s: 8, noise_sigma: 2.5}
look:
  robots: nao
  carpet: {stripe_m: 0.75, stripe_contrast: 0.06, texture: 0.08}
  line_wear: 0.25
  light: {azimuth_deg: 30, elevation_deg: 70, shadows: 0.35, self_shadow: 0.4}
  walls: [225, 225, 220]
  people: 14
  furniture: true
robot:
  path:
    - {t: 0, x: -3.0, y: -0.5, theta: 0.1}
    - {t: 15, x: -1.0, y: 0.0, theta: 0.0}
    - {t: 30, x: -3.0, y: -0.5, theta: 0.1}
  head: {yaw_amplitude_rad: 1.0, yaw_period_s: 5, pitch_rad: 0.12}
  sway_rad: 0.015
robots:
  - {id: 1, jersey: blue, arms: down, path: [{t: 0, x: -1.8, y: 0.6, theta: 0.0}]}
  - {id: 2, jersey: blue, arms: back, path: [{t: 0, x: -0.8, y: -1.2, theta: 0.5}]}
  - {id: 3, jersey: blue, arms: forward, path: [{t: 0, x: 0.5, y: 1.5, theta: -0.3}, {t: 30, x: -0.5, y: 1.0, theta: -0.3}]}
  - {id: 4, jersey: blue, arms: wide, path: [{t: 0, x: -4.2, y: 0.0, theta: 0.0}]}
  - {id: 5, jersey: red, arms: down, path: [{t: 0, x: 0.3, y: -0.4, theta: 3.1}]}
  - {id: 6, jersey: red, arms: back, path: [{t: 0, x: 1.2, y: 0.8, theta: 3.0}, {t: 30, x: 0.2, y: 0.2, theta: 3.0}]}
  - {id: 7, jersey: red, arms: forward, path: [{t: 0, x: -1.0, y: 2.2, theta: -2.0}]}
  - {id: 8, jersey: red, arms: wide, path: [{t: 0, x: 2.5, y: -1.5, theta: 2.5}]}
  - {id: 9, jersey: red, arms: down, path: [{t: 0, x: 4.2, y: 0.0, theta: 3.14}]}
ball:
  path:
    - {t: 0, x: -0.5, y: 0.2}
    - {t: 10, x: 0.5, y: -0.3}
    - {t: 30, x: 0.5, y: -0.3}
boards:
  - {x: -2.0, y: 4.3, theta: -1.5708, width: 3.0, height: 0.6, colour: orange}
  - {x: 2.0, y: -4.3, theta: 1.5708, width: 3.0, height: 0.6, colour: orange}
