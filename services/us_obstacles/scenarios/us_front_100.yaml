# Sonar acceptance (issue 5): one robot straight ahead, centre 1.0 m in front of our standing
# robot (the sonar hears its front, 0.15 m closer). Format: sim/README.md.
name: us_front_100
description: one robot 1.00 m straight ahead, both standing
seed: 11
duration_s: 10
robot:
  path:
    - {t: 0, x: -2.0, y: 0.0, theta: 0.0}
robots:
  - {id: 1, jersey: red, arms: down, path: [{t: 0, x: -1.0, y: 0.0, theta: 3.14}]}
