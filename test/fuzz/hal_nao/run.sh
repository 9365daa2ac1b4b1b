#!/bin/sh
# Fuzzes the LoLA sensor decoder for a bounded time (CI): configures a clang build of just the
# fuzz target, seeds a corpus with a LoLA frame built by hand, runs libFuzzer.
#   test/fuzz/hal_nao/run.sh [seconds]        (default 30; exit status non-zero on a finding)
set -eu
SECONDS_TO_RUN=${1:-30}
ROOT=$(cd "$(dirname "$0")/../../.." && pwd)
BUILD=${NAOSTACK_FUZZ_BUILD:-$ROOT/build-fuzz-hal}
CC=${CC:-clang-14}
CXX=${CXX:-clang++-14}
mkdir -p "$BUILD"
cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER="$CC" -DCMAKE_CXX_COMPILER="$CXX" \
  -DNAOSTACK_FUZZ=ON -DNAOSTACK_BENCHMARKS=OFF -DNAOSTACK_INTEROP=OFF >"$BUILD/configure.log" 2>&1 ||
  { cat "$BUILD/configure.log"; exit 1; }
ninja -C "$BUILD" fuzz_lola_decode
CORPUS="$BUILD/fuzz_corpus_lola"
mkdir -p "$CORPUS"
python3 "$ROOT/test/fuzz/hal_nao/seed.py" "$CORPUS/frame_896"
cd "$BUILD"
exec "$BUILD/bin/fuzz_lola_decode" -max_total_time="$SECONDS_TO_RUN" -rss_limit_mb=1024 \
  -dict="$ROOT/test/fuzz/hal_nao/lola.dict" -print_final_stats=1 "$CORPUS"
