#!/bin/sh
# Runs on the robot (over ssh from `naostack deploy`), or locally for a target directory:
#   robot-install.sh PREFIX
# Installs the systemd user units (or starts the compose file), sets the robot's identity from
# PREFIX/share/naostack/identity/robot.env and restarts naostack. Overridable for tests and
# special setups:
#   NAOSTACK_UNIT_DIR   where user units go (default ~/.config/systemd/user)
#   NAOSTACK_SYSTEMCTL  systemctl command (default systemctl)
#   NAOSTACK_COMPOSE    compose command (default docker-compose)
#   NAOSTACK_NO_RESTART=1  install only
#   NAOSTACK_SET_HOSTNAME=1  also set the host name to the robot name (needs root)
set -eu
prefix=${1:?usage: robot-install.sh PREFIX}
identity="$prefix/share/naostack/identity"
[ -r "$identity/robot.env" ] || { echo "robot-install: $identity/robot.env missing" >&2; exit 1; }
# shellcheck disable=SC1091
. "$identity/robot.env"
systemctl=${NAOSTACK_SYSTEMCTL:-systemctl}
# A deploy returns the robot to the numbers it was deployed with: a number `naostack replace`
# gave it at run time (kept by the identity node) is forgotten.
rm -f "$prefix/var/identity-kept.yaml"

if [ "${NAOSTACK_SET_HOSTNAME:-0}" = 1 ]; then
  hostnamectl set-hostname "$NAOSTACK_ROBOT"
fi

case "$NAOSTACK_INSTALL" in
systemd)
  unit_dir=${NAOSTACK_UNIT_DIR:-$HOME/.config/systemd/user}
  mkdir -p "$unit_dir"
  for unit in "$prefix"/share/naostack/deploy/systemd/*; do
    sed "s|@PREFIX@|$prefix|g" "$unit" > "$unit_dir/$(basename "$unit")"
  done
  echo "robot-install: $NAOSTACK_ROBOT (player $NAOSTACK_PLAYER, team $NAOSTACK_TEAM): units in $unit_dir"
  if [ "${NAOSTACK_NO_RESTART:-0}" = 1 ]; then
    echo "robot-install: not restarting (NAOSTACK_NO_RESTART=1)"
    exit 0
  fi
  $systemctl --user daemon-reload
  $systemctl --user enable naostack.service
  $systemctl --user restart naostack.service
  echo "robot-install: naostack.service restarted"
  ;;
compose)
  compose=${NAOSTACK_COMPOSE:-docker-compose}
  echo "robot-install: $NAOSTACK_ROBOT (player $NAOSTACK_PLAYER, team $NAOSTACK_TEAM): compose"
  if [ "${NAOSTACK_NO_RESTART:-0}" = 1 ]; then
    $compose -f "$prefix/share/naostack/deploy/compose.yaml" --env-file "$identity/robot.env" config -q
    exit 0
  fi
  $compose -f "$prefix/share/naostack/deploy/compose.yaml" --env-file "$identity/robot.env" up -d --force-recreate
  ;;
*)
  echo "robot-install: NAOSTACK_INSTALL must be systemd or compose, is '$NAOSTACK_INSTALL'" >&2
  exit 1
  ;;
esac
