# `naostack sim`: the whole stack on the simulator with the monitor (the README's main command).
# One process per service group, as on the robot; every entry but the simulator is optional so
# the stack runs with whatever this build has (a missing one is named and skipped).
stack: sim
robot: sim                  # DDS partition of the simulated robot (--robot overrides)
profile: loopback           # never leaves 127.0.0.1 (DESIGN.md §7)
ready_timeout_s: 10.0       # report who is not ready after this long
restart:                    # for every process unless it says otherwise
  initial_backoff_s: 0.1    # a crashed service is back within a second
  backoff_factor: 2.0       # then 0.2, 0.4, ... s
  max_backoff_s: 5.0
  max_restarts: 5           # at most 5 restarts within window_s, then the process is failed
  window_s: 60.0
  reset_after_s: 30.0       # a run of 30 s is healthy again: backoff starts over
processes:
  - name: sim               # simulated NAO: LoLA socket, cameras, odometry, ground truth
    exec: naostack-sim
    services: [sim]         # publishes nao/service_status as node "sim"
    hold_stop_signals: true # started with SIGINT/SIGTERM blocked: it collects them (a stop during start-up waits)
  - name: hal_nao           # LoLA bridge to the simulator's socket
    nodes: [hal_nao]
    optional: true
  - name: field_color       # the field-colour model (a process of its own: it and field_boundary
    nodes: [field_color]    # read each other's output; composed, Fast DDS delivers in-process
    optional: true          # samples synchronously under each node's lock: a deadlock)
  - name: perception        # both image consumers composed: one participant, shared memory
    nodes: [field_boundary, visual_obstacles]
    optional: true
  - name: obstacles
    nodes: [us_obstacles, obstacle_model]
    optional: true
  - name: logger
    nodes: [logger]
    nice: 10                # logging never competes with perception (§4.1: idle-priority writer)
    stop_timeout_s: 10.0    # at nice 10 on a loaded machine its stop (last block, two participants) takes
    optional: true          # seconds; a SIGKILL at the default 3 s loses what it had buffered
  - name: health
    nodes: [health]
    optional: true
  - name: gamecontroller    # the robot's identity (team and player number), the GameController bridge
    nodes: [identity, gamecontroller, team_comm]  # and the SPL team messages (on 127.0.0.0/8 only)
    overlays: ["stacks/sim-identity"]
    optional: true
  - name: monitor           # the laptop's web page, http://127.0.0.1:8088
    exec: naostack-monitor
    ready: started
    hold_stop_signals: true
    optional: true

# Inputs that no process of this stack writes, and where they come from (describe_test checks
# that every other input of every node has a producer here).
from_outside:
  nao/joint_command: "motion control, not part of naostack yet: hal_nao holds its safety pose without it"
  nao/leds: "behaviour, not part of naostack yet (health writes it only with leds.enabled)"
  nao/launcher_status: "the launcher that runs this stack (naostack sim / naostack run)"
  team/identity_request: "the team laptop: naostack replace ROBOT gives a robot another number"
  sim/fault: "the chaos runner (naostack-chaos) and tests: faults for the simulated hardware"
