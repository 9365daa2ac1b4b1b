#!/usr/bin/env bash
# Builds the log reader's libFuzzer target with clang-14 (ASan + UBSan) in its own build folder
# and fuzzes it for 30 s (override: MAX_TIME=300 test/fuzz/logger/run.sh). Exit code non-zero
# on a crash; the crashing input is left in the build folder (crash-*).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../../.." && pwd)
BUILD=${BUILD:-$ROOT/build-fuzz-logger}
MAX_TIME=${MAX_TIME:-30}
mkdir -p "$BUILD"
cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
  -DNAOSTACK_FUZZ=ON -DNAOSTACK_BENCHMARKS=OFF -DNAOSTACK_INTEROP=OFF > "$BUILD/configure.log" 2>&1 \
  || { cat "$BUILD/configure.log"; exit 1; }
ninja -C "$BUILD" fuzz_log_reader
CORPUS="$BUILD/corpus-log-reader"
mkdir -p "$CORPUS"
cd "$BUILD"
NAOSTACK_FUZZ_SEED_DIR="$CORPUS" ./bin/fuzz_log_reader -max_total_time="$MAX_TIME" \
  -max_len=65536 -rss_limit_mb=1024 -print_final_stats=1 "$CORPUS"
