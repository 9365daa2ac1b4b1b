#!/usr/bin/env bash
# Installs what naostack needs from Debian's archive and builds it into build/.
# Idempotent: a second run only rebuilds what changed. Needs root (or sudo) for apt.
set -euo pipefail
cd "$(dirname "$0")/.."

export DEBIAN_FRONTEND=noninteractive
packages=$(sed -e 's/#.*//' scripts/packages.txt | xargs)
missing=$(dpkg-query -W -f='${Package} ${Status}\n' $packages 2>/dev/null | awk '$4 != "installed" {print $1}' || true)
# dpkg-query says nothing for packages it has never heard of: count those as missing too.
known=$(dpkg-query -W -f='${Package}\n' $packages 2>/dev/null || true)
for p in $packages; do
  grep -qx "$p" <<<"$known" || missing="$missing $p"
done
if [ -n "$(echo $missing)" ]; then
  echo "setup: installing$missing"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends $missing
fi

# Build with the system toolchain (not a user's pyenv or similar on PATH).
export PATH="/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPython3_EXECUTABLE=/usr/bin/python3 >/dev/null
ninja -C build -j "$(nproc)"
