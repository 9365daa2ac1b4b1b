# Sonar acceptance (issue 5): walking and turning on an empty part of the field (goal posts and
# other robots out of sonar range): no obstacle may be reported. Format: sim/README.md.
name: us_empty_walk
description: walking and turning with nothing within sonar range
seed: 15
duration_s: 30
robot:
  path:
    - {t: 0, x: -2.0, y: 0.0, theta: 0.0}
    - {t: 10, x: -1.0, y: 0.5, theta: 1.0}
    - {t: 20, x: -2.0, y: -0.5, theta: -1.0}
    - {t: 30, x: -2.0, y: 0.0, theta: 0.0}
