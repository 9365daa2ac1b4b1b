#!/usr/bin/env bash
# Sets everything up, builds, and runs every test: unit, integration (real processes over Fast
# DDS on loopback), interop (Cyclone DDS), fuzzers for a bounded time. Exits non-zero on any
# failure. CI runs this through .ci/run.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export PATH="/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin"

# Fast DDS leaves these behind after a crash; ours only (the tests run as this user).
cleanup_shm() { find /dev/shm -maxdepth 1 \( -name 'fast_datasharing_*' -o -name 'fastrtps_*' -o -name 'sem.fastrtps_*' \) -user "$(id -u)" -mmin +60 -delete 2>/dev/null || true; }
cleanup_shm

# The Containerfile linter (dockerfilelint, npm registry) for deploy/validate.sh; without npm the
# validation test reports itself skipped.
if command -v npm >/dev/null 2>&1; then
  (cd deploy/lint && npm ci --no-audit --no-fund --loglevel=error) || echo "test.sh: npm ci in deploy/lint failed: the Containerfile lint will be skipped"
fi

# Foxglove's own client and decoders for the Foxglove bridge's acceptance test. Without npm (or
# when npm ci fails) that test fails and says why: it is never skipped.
if command -v npm >/dev/null 2>&1; then
  (cd test/integration/foxglove && npm ci --no-audit --no-fund --loglevel=error) || echo "test.sh: npm ci in test/integration/foxglove failed: test_foxglove will fail"
else
  echo "test.sh: no npm: test_foxglove will fail (scripts/packages.txt installs nodejs)"
fi

status=0
# Code style: every tracked C++ file as .clang-format says.
bash scripts/check-format.sh || status=1

# One test at a time: several tests measure rates and restart times of real processes, and two
# at once on two cores make them measure each other.
(cd build && ctest --output-on-failure --timeout 600) || status=1

# Fuzz targets, bounded: each area's run.sh builds its target with clang and runs it.
for f in test/fuzz/*/run.sh; do
  [ -f "$f" ] || continue
  echo "== fuzz: $f"
  MAX_TIME="${FUZZ_SECONDS:-30}" bash "$f" "${FUZZ_SECONDS:-30}" || status=1
done

cleanup_shm
if [ "$status" -ne 0 ]; then
  # The fuzzers' output follows ctest's: name the failed tests again last, where a reader of the
  # log's tail sees them.
  if [ -s build/Testing/Temporary/LastTestsFailed.log ]; then
    echo "failed tests:"
    sed 's/^/  /' build/Testing/Temporary/LastTestsFailed.log
  fi
  echo "naostack tests: FAILED"
else
  echo "naostack tests: all passed"
fi
exit "$status"
