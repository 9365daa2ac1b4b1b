#!/usr/bin/env bash
# The interop suite as one command: builds (via setup.sh) and runs every ctest labelled interop:
# Cyclone DDS against naostack for every topic both ways, the services against Cyclone, two hosts
# in network namespaces (needs root), DDS Security. Results table: docs/interop.md.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cd build && ctest -L interop --output-on-failure "$@"
