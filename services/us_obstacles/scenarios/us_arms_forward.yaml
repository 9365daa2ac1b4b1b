# Sonar acceptance (issue 22): standing with both arms held in front of the chest (shoulder pitch
# 0.35 rad) and a robot 0.8 m ahead: most echoes are the own arms. Format: sim/README.md.
name: us_arms_forward
description: arms held in front, a robot 0.8 m ahead, standing
seed: 25
duration_s: 15
robot:
  path:
    - {t: 0, x: -2.0, y: 0.0, theta: 0.0}
  arms: forward
robots:
  - {id: 1, jersey: red, arms: down, path: [{t: 0, x: -1.2, y: 0.0, theta: 3.14}]}
