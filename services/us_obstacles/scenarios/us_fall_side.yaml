# Sonar acceptance (issue 22): standing beside a robot 0.7 m ahead, then falling to the left and
# lying on the side: the left cone hears the floor, the right one the sky. Format: sim/README.md.
name: us_fall_side
description: a robot 0.7 m ahead, fall to the left at t = 5 s, lie until the end
seed: 23
duration_s: 15
robot:
  path:
    - {t: 0, x: -2.0, y: 0.0, theta: 0.0}
  fall: {t: 5.0, direction: left, duration_s: 0.8}
robots:
  - {id: 1, jersey: blue, arms: down, path: [{t: 0, x: -1.3, y: 0.0, theta: 3.14}]}
