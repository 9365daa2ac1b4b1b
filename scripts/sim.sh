#!/usr/bin/env bash
# Sets everything up and runs the main job: the whole naostack stack against the simulator, with
# the monitor on http://127.0.0.1:8088. Ctrl-C stops it in order.
# Extra arguments go to `naostack sim` (see `build/bin/naostack sim --help`).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export NAOSTACK_CONFIG_DIR="$PWD/config"
export FASTRTPS_DEFAULT_PROFILES_FILE="$PWD/config/qos/naostack.xml"
exec build/bin/naostack sim "$@"
