# The stack a NAO runs (installed by `naostack deploy`, started by the naostack.service user unit).
# Per-robot overlays: config/robots/<robot>/ (calibration) and the identity deploy writes
# (team and player number).
stack: robot
profile: robot              # SHM between services, UDP to the peers of NAOSTACK_PEERS
ready_timeout_s: 10.0
restart:
  initial_backoff_s: 0.1
  backoff_factor: 2.0
  max_backoff_s: 5.0
  max_restarts: 5
  window_s: 60.0
  reset_after_s: 30.0
processes:
  - name: hal_nao           # the 12 ms LoLA cycle: highest priority, its own core
    nodes: [hal_nao]
    realtime_priority: 50
    cpus: [3]
    overlays: ["robots/${robot}", "${config}/../identity"]
  - name: perception        # cameras and their consumers composed: images stay in one process
    nodes: [camera, field_boundary, visual_obstacles]
    cpus: [0, 1, 2]
    overlays: ["robots/${robot}", "${config}/../identity"]
  - name: obstacles
    nodes: [us_obstacles, obstacle_model]
    overlays: ["robots/${robot}", "${config}/../identity"]
  - name: logger
    nodes: [logger]
    nice: 19                # §4.1: the writer runs at idle priority
    overlays: ["robots/${robot}", "${config}/../identity"]
  - name: health
    nodes: [health]
    overlays: ["robots/${robot}", "${config}/../identity"]
  - name: gamecontroller
    nodes: [gamecontroller]
    overlays: ["robots/${robot}", "${config}/../identity"]

# Inputs that no process of this stack writes, and where they come from (describe_test checks
# that every other input of every node has a producer here).
from_outside:
  nao/joint_command: "motion control, not part of naostack yet: hal_nao holds its safety pose without it"
  nao/leds: "behaviour, not part of naostack yet (health writes it only with leds.enabled)"
  nao/odometry: "the walking engine, not part of naostack yet (the simulator writes it in the sim stack)"
  nao/launcher_status: "the launcher that runs this stack (naostack run, the naostack.service unit)"
  sim/ground_truth: "the simulator only: logged when the stack runs against it"
