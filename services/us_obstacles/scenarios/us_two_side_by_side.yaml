# A limit of the NAO V6's two sonar cones: two robots side by side 0.5 m apart at the same range
# are both cones' nearest echo at the same distance, so a standing robot reports one obstacle
# between them (README.md). Format: sim/README.md.
name: us_two_side_by_side
description: two robots side by side 0.5 m apart, 0.6 m ahead, our robot standing
seed: 13
duration_s: 10
robot:
  path:
    - {t: 0, x: -2.0, y: 0.0, theta: 0.0}
robots:
  - {id: 1, jersey: red, arms: down, path: [{t: 0, x: -1.4, y: 0.25, theta: 3.14}]}
  - {id: 2, jersey: blue, arms: down, path: [{t: 0, x: -1.4, y: -0.25, theta: 3.14}]}
