# The team's robots, for `naostack deploy` and `naostack preflight` (deploy/README.md).
# Addresses follow the SPL convention 10.0.<team>.<robot>; the DDS "robot" profile uses the
# other robots' addresses as unicast discovery peers (no multicast on competition Wi-Fi).

team_number: 5                # our SPL team number; written into every robot's GameController overlay
domain: 0                     # DDS domain of the team (robots and the laptop must agree)
stack: stacks/robot.yaml      # stack file the robots run, relative to config/
network:
  subnet: 10.0.5.0/24         # every robot address must lie in it (preflight checks)
  ssh_user: nao               # the NAO's user
  prefix: /home/nao/naostack  # install folder on the robot
  install: systemd            # systemd (user units, the launcher) | compose (one container per service)
# Record of builds that played a test game (`naostack played VERSION`), relative to this file.
played_builds: played_builds.yaml
preflight:
  health_wait_s: 3.0          # listen this long for team/health (published at 1 Hz)
  # Below half a charge a robot may not last a 10-minute half plus the test kickoff 30 minutes
  # before (§5.1); the team decides the exact value, it is one number here.
  min_battery_charge: 0.5
  # Hottest joint allowed at kickoff: NAO joint motors lose torque when hot and the robot falls
  # more (§5.1 "playing with damaged or insufficiently calibrated robots ... fall very often").
  max_joint_temperature_c: 60.0
  require_manifest: true      # a robot without the manifest `naostack deploy` writes is no-go
robots:
  - {name: nao1, address: 10.0.5.11, player: 1}
  - {name: nao2, address: 10.0.5.12, player: 2}
  - {name: nao3, address: 10.0.5.13, player: 3}
  - {name: nao4, address: 10.0.5.14, player: 4}
  - {name: nao5, address: 10.0.5.15, player: 5}
  # The booted replacement robot at the field (§5.2): takes the number of the robot it replaces.
  - {name: nao6, address: 10.0.5.16, player: 5, substitute: true}
