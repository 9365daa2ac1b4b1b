#!/usr/bin/env bash
# Builds the team message parser's libFuzzer target with clang-14 (ASan + UBSan) in its own build
# folder and fuzzes it for a bounded time: test/fuzz/team_comm/run.sh [seconds] (default 30;
# MAX_TIME works too). Seeds (valid messages of every shape) are written by the target itself.
# Exit code non-zero on a finding; the crashing input is left in the build folder (crash-*).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../../.." && pwd)
BUILD=${BUILD:-$ROOT/build-fuzz-team-comm}
MAX_TIME=${1:-${MAX_TIME:-30}}
mkdir -p "$BUILD"
cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
  -DNAOSTACK_FUZZ=ON -DNAOSTACK_BENCHMARKS=OFF -DNAOSTACK_INTEROP=OFF > "$BUILD/configure.log" 2>&1 \
  || { cat "$BUILD/configure.log"; exit 1; }
ninja -C "$BUILD" fuzz_team_message
CORPUS="$BUILD/corpus-team-message"
mkdir -p "$CORPUS"
cd "$BUILD"
NAOSTACK_FUZZ_SEED_DIR="$CORPUS" ./bin/fuzz_team_message -max_total_time="$MAX_TIME" \
  -max_len=256 -print_final_stats=1 "$CORPUS"
