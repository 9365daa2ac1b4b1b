# The stack a NAO runs (installed by `naostack deploy`, started by the naostack.service user unit).
# Per-robot overlays: config/robots/<robot>/ (calibration) and the identity deploy writes
# (identity/identity.yaml: team and player number, goalkeeper; the identity node publishes it on
# nao/identity and every other node follows that).
#
# Each process has the narrowest DDS participant profile that serves it (issue 23):
#   loopback  robot-local: SHM and 127.0.0.1 only (sockets bound to 127.0.0.1), unreachable from
#             the network. hal_nao (the only reader of the actuator topics nao/joint_command and
#             nao/leds), the camera, the launcher and whatever the laptop does not show.
#   robot     network, team-facing: UDP to the team's peers as well. Only processes whose output
#             the laptop shows (health, thumbnails, field boundary, obstacles seen, game state);
#             none of them reads an actuator topic (test_stack_profiles checks every stack file:
#             it found obstacle_model reading nao/joint_command, so that one is robot-local).
# With DDS Security (the default of `naostack deploy`) every process is authenticated with the
# robot's identity, whatever its profile.
stack: robot
profile: loopback           # the default for processes that name none, and the launcher's own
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
    profile: loopback       # reads nao/joint_command and nao/leds: never on the network
    realtime_priority: 50
    cpus: [3]
    overlays: ["robots/${robot}", "${config}/../identity"]
  - name: camera            # both cameras; images reach perception over shared memory
    nodes: [camera]
    profile: loopback
    cpus: [0, 1, 2]
    overlays: ["robots/${robot}", "${config}/../identity"]
  - name: field_color       # the field-colour model of both cameras (a process of its own: it and
    nodes: [field_color]    # field_boundary read each other's output; composed, Fast DDS delivers
    profile: loopback       # in-process samples synchronously under each node's lock: a deadlock)
    cpus: [0, 1, 2]
    overlays: ["robots/${robot}", "${config}/../identity"]
  - name: perception        # field boundary and obstacles from the images, shown by the monitor
    nodes: [field_boundary, visual_obstacles]
    profile: robot
    cpus: [0, 1, 2]
    overlays: ["robots/${robot}", "${config}/../identity"]
  - name: us_obstacles      # the ultrasound grid, shown by the monitor
    nodes: [us_obstacles]
    profile: robot
    overlays: ["robots/${robot}", "${config}/../identity"]
  - name: obstacle_model    # reads nao/joint_command (commanded arm pitch): robot-local, so the
    nodes: [obstacle_model] # monitor does not get the fused model from a deployed robot
    profile: loopback
    overlays: ["robots/${robot}", "${config}/../identity"]
  - name: logger            # thumbnails for the monitor
    nodes: [logger]
    profile: robot
    nice: 19                # §4.1: the writer runs at idle priority
    stop_timeout_s: 10.0    # at nice 19 its stop takes seconds on a busy CPU; SIGKILL loses the buffer
    # stacks/robot-logger: the logged topics without the actuator topics (a reader of them on
    # the network profile could be fed by anyone who can reach it).
    overlays: ["robots/${robot}", "${config}/../identity", "stacks/robot-logger"]
  - name: health            # team/health for the laptop
    nodes: [health]
    profile: robot
    overlays: ["robots/${robot}", "${config}/../identity"]
  - name: gamecontroller    # nao/identity (the robot's numbers, changed by `naostack replace`),
    nodes: [identity, gamecontroller, team_comm]  # game/state and the SPL team messages
    profile: robot
    overlays: ["robots/${robot}", "${config}/../identity"]

# Inputs that no process of this stack writes, and where they come from (describe_test checks
# that every other input of every node has a producer here).
from_outside:
  nao/joint_command: "motion control, not part of naostack yet: hal_nao holds its safety pose without it"
  nao/leds: "behaviour, not part of naostack yet (health writes it only with leds.enabled)"
  nao/odometry: "the walking engine, not part of naostack yet (the simulator writes it in the sim stack)"
  nao/launcher_status: "the launcher that runs this stack (naostack run, the naostack.service unit)"
  sim/ground_truth: "the simulator only: logged when the stack runs against it"
  team/identity_request: "the team laptop: naostack replace ROBOT gives a robot another number"
