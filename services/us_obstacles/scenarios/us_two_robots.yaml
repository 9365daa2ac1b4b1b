# Sonar acceptance (issue 5): two robots 0.5 m apart, one front-left (heard by the left cone
# only), one further away and to the right (the right cone's nearest echo). Format: sim/README.md.
name: us_two_robots
description: two robots 0.5 m apart at different ranges, our robot standing
seed: 12
duration_s: 10
robot:
  path:
    - {t: 0, x: -2.0, y: 0.0, theta: 0.0}
robots:
  - {id: 1, jersey: red, arms: down, path: [{t: 0, x: -1.5, y: 0.45, theta: 3.14}]}
  - {id: 2, jersey: blue, arms: down, path: [{t: 0, x: -1.1, y: 0.15, theta: 3.14}]}
