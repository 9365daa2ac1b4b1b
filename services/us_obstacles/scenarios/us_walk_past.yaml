# Sonar acceptance (issue 5): walking 2 m at 0.2 m/s past a robot 0.45 m to the left of the path,
# then standing 1 m beyond it: the obstacle stays in the grid after it leaves the cones, until
# forgotten. Format: sim/README.md.
name: us_walk_past
description: walk past a robot 0.45 m left of the path, then stand
seed: 14
duration_s: 30
robot:
  path:
    - {t: 0, x: -3.0, y: 0.0, theta: 0.0}
    - {t: 10, x: -1.0, y: 0.0, theta: 0.0}
robots:
  - {id: 1, jersey: red, arms: down, path: [{t: 0, x: -2.0, y: 0.45, theta: 3.14}]}
