# One container per service, all from the same image (deploy/Containerfile), on a NAO.
# Host network (DDS unicast to the team, GameController broadcast) and host IPC (Fast DDS shared
# memory and data-sharing in /dev/shm), the LoLA socket and the log folder mounted, real-time
# limits for the LoLA cycle. Values come from robot.env (`naostack deploy` writes it):
#   docker-compose -f compose.yaml --env-file robot.env up -d
# The deployed config (with the calibration overlays config/robots/<robot>/) and the identity
# overlay are mounted over the image's, the robot's DDS Security identity at the path robot.env
# names (NAOSTACK_SECURITY_DIR; empty with --insecure). As in config/stacks/robot.yaml, each
# service has the narrowest participant profile: loopback (robot-local) unless the laptop shows
# its output (robot). Format 2.4: the one with cpuset and cpu_rt_runtime.
version: "2.4"

x-naostack: &naostack
  image: "naostack:${NAOSTACK_VERSION:-latest}"
  network_mode: host
  ipc: host
  restart: unless-stopped
  init: true
  stop_signal: SIGTERM
  stop_grace_period: 10s
  environment:
    NAOSTACK_ROBOT: "${NAOSTACK_ROBOT:-nao}"
    NAOSTACK_DOMAIN: "${NAOSTACK_DOMAIN:-0}"
    NAOSTACK_PEERS: "${NAOSTACK_PEERS:-}"
    NAOSTACK_CONFIG_DIR: /opt/naostack/share/naostack/config
    NAOSTACK_SECURITY_DIR: "${NAOSTACK_SECURITY_DIR:-}"
    NAOSTACK_SECURITY_IDENTITY: "${NAOSTACK_SECURITY_IDENTITY:-}"
    NAOSTACK_INSECURE: "${NAOSTACK_INSECURE:-}"
  volumes:
    - "${NAOSTACK_PREFIX:-/home/nao/naostack}/share/naostack/config:/opt/naostack/share/naostack/config:ro"
    - "${NAOSTACK_PREFIX:-/home/nao/naostack}/share/naostack/identity:/opt/naostack/share/naostack/identity:ro"
    - "${NAOSTACK_PREFIX:-/home/nao/naostack}/share/naostack/security:${NAOSTACK_PREFIX:-/home/nao/naostack}/share/naostack/security:ro"
    - "${NAOSTACK_LOG_DIR:-/home/nao/logs}:/var/log/naostack"
  ulimits:
    rtprio: 99
    memlock: -1
    nofile: 4096

# naostack-node robot-local (loopback profile) or team-facing (robot profile), with the overlays:
# calibration, then identity.
x-local: &local ["naostack-node", "--profile", "loopback",
                 "--overlay", "/opt/naostack/share/naostack/config/robots/${NAOSTACK_ROBOT:-nao}",
                 "--overlay", "/opt/naostack/share/naostack/identity"]
x-team: &team ["naostack-node", "--profile", "robot",
               "--overlay", "/opt/naostack/share/naostack/config/robots/${NAOSTACK_ROBOT:-nao}",
               "--overlay", "/opt/naostack/share/naostack/identity"]
# The team-facing logger without the actuator topics (config/stacks/robot-logger).
x-team-logger: &team_logger ["naostack-node", "--profile", "robot",
                             "--overlay", "/opt/naostack/share/naostack/config/robots/${NAOSTACK_ROBOT:-nao}",
                             "--overlay", "/opt/naostack/share/naostack/identity",
                             "--overlay", "/opt/naostack/share/naostack/config/stacks/robot-logger"]

services:
  hal_nao:
    <<: *naostack
    entrypoint: *local
    command: ["hal_nao"]
    cap_add: [SYS_NICE, IPC_LOCK]
    cpuset: "3"
    cpu_rt_runtime: 950000
    volumes:
      - "${NAOSTACK_PREFIX:-/home/nao/naostack}/share/naostack/config:/opt/naostack/share/naostack/config:ro"
      - "${NAOSTACK_PREFIX:-/home/nao/naostack}/share/naostack/identity:/opt/naostack/share/naostack/identity:ro"
      - "${NAOSTACK_PREFIX:-/home/nao/naostack}/share/naostack/security:${NAOSTACK_PREFIX:-/home/nao/naostack}/share/naostack/security:ro"
      - "${NAOSTACK_LOG_DIR:-/home/nao/logs}:/var/log/naostack"
      # LoLA's socket: LoLA (the server) must be up before the container starts.
      - "/tmp/robocup:/tmp/robocup"
  camera:
    <<: *naostack
    entrypoint: *local
    command: ["camera"]
    cpuset: "0-2"
    devices:
      - "/dev/video0:/dev/video0"
      - "/dev/video1:/dev/video1"
  perception:
    <<: *naostack
    entrypoint: *team
    command: ["field_boundary,visual_obstacles"]
    cpuset: "0-2"
  us_obstacles:
    <<: *naostack
    entrypoint: *team
    command: ["us_obstacles"]
  obstacle_model:
    # reads nao/joint_command: robot-local
    <<: *naostack
    entrypoint: *local
    command: ["obstacle_model"]
  logger:
    <<: *naostack
    entrypoint: *team_logger
    command: ["logger"]
  health:
    <<: *naostack
    entrypoint: *team
    command: ["health"]
    volumes:
      - "${NAOSTACK_PREFIX:-/home/nao/naostack}/share/naostack/config:/opt/naostack/share/naostack/config:ro"
      - "${NAOSTACK_PREFIX:-/home/nao/naostack}/share/naostack/identity:/opt/naostack/share/naostack/identity:ro"
      - "${NAOSTACK_PREFIX:-/home/nao/naostack}/share/naostack/security:${NAOSTACK_PREFIX:-/home/nao/naostack}/share/naostack/security:ro"
      - "${NAOSTACK_LOG_DIR:-/home/nao/logs}:/var/log/naostack"
      - "/sys/class/thermal:/sys/class/thermal:ro"
  gamecontroller:
    <<: *naostack
    entrypoint: *team
    command: ["identity", "gamecontroller", "team_comm"]
