#!/bin/sh
# Builds the GameController parser fuzz target with clang (libFuzzer + ASan + UBSan) in its own
# build dir and runs it for a bounded time. Usage: test/fuzz/gamecontroller/run.sh [seconds]
# Exit status non-zero on a finding (the crashing input is left in the build dir).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
build=${NAOSTACK_FUZZ_BUILD:-$root/build-fuzz-gamecontroller}
seconds=${1:-30}
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
  -DNAOSTACK_FUZZ=ON -DNAOSTACK_TESTS=ON -DNAOSTACK_BENCHMARKS=OFF -DNAOSTACK_INTEROP=OFF \
  -DNAOSTACK_SANITIZE=address,undefined >/dev/null
ninja -C "$build" -j2 fuzz_gc_parser
work=$build/fuzz-gamecontroller
mkdir -p "$work/corpus"
cp "$here"/corpus/* "$work/corpus/" 2>/dev/null || true
cd "$work"
exec "$build/bin/fuzz_gc_parser" -max_total_time="$seconds" -max_len=512 corpus
