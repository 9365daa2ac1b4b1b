# Sonar acceptance (issue 22): walking, then falling forward and lying on the front. Nothing is
# within the sonar's range: every echo while falling and lying is the floor, which must not enter
# the grid (§2.1 assumes an upright torso). Format: sim/README.md.
name: us_fall_forward
description: walk 0.6 m, fall forward at t = 4 s, lie until the end
seed: 22
duration_s: 15
robot:
  path:
    - {t: 0, x: -3.0, y: 0.0, theta: 0.0}
    - {t: 4, x: -2.4, y: 0.0, theta: 0.0}
  fall: {t: 4.0, direction: forward, duration_s: 0.8}
