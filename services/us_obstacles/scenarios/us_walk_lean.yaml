# Sonar acceptance (issue 22): walking with the torso pitched 3 deg forward and swaying 1 deg at
# the step frequency (a forward-leaning walk). The floor echo then comes at about 1.05-1.2 m,
# inside the grid's 1.2 m range; nothing else is near. Format: sim/README.md.
name: us_walk_lean
description: 3 m walk leaning 3 deg forward with 1 deg pitch sway, nothing in range
seed: 24
duration_s: 20
robot:
  path:
    - {t: 0, x: -3.0, y: 0.5, theta: 0.0}
    - {t: 20, x: 0.0, y: 0.5, theta: 0.0}
  pitch_rad: 0.0524
  pitch_sway_rad: 0.0175
