#!/bin/sh
# Offline validation of the container files, for CI:
#   docker-compose config  (Debian's docker-compose 1.29: apt-get install docker-compose)
#   dockerfilelint         (npm: cd deploy/lint && npm ci)
#   systemd-analyze verify (the unit files, with @PREFIX@ filled in)
# Exit status non-zero on the first failure; a missing tool is an error too, except with
# NAOSTACK_VALIDATE_SKIP_MISSING=1 (ctest), where it exits 77 (skipped) naming the tool.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
missing() {
  echo "validate: $1 missing: $2" >&2
  if [ "${NAOSTACK_VALIDATE_SKIP_MISSING:-0}" = 1 ]; then exit 77; fi
  exit 1
}
command -v docker-compose >/dev/null 2>&1 || missing docker-compose "apt-get install docker-compose"
docker-compose -f "$here/compose.yaml" config -q
echo "validate: compose.yaml ok (docker-compose config)"
[ -x "$here/lint/node_modules/.bin/dockerfilelint" ] || missing dockerfilelint "(cd deploy/lint && npm ci)"
"$here/lint/node_modules/.bin/dockerfilelint" "$here/Containerfile"
echo "validate: Containerfile ok (dockerfilelint)"
if command -v systemd-analyze >/dev/null 2>&1; then
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  mkdir -p "$tmp/bin" "$tmp/share/naostack/identity" "$tmp/units"
  printf '#!/bin/sh\n' > "$tmp/bin/naostack"
  cp "$tmp/bin/naostack" "$tmp/bin/naostack-node"
  chmod +x "$tmp/bin/naostack" "$tmp/bin/naostack-node"
  : > "$tmp/share/naostack/identity/robot.env"
  for u in "$here"/systemd/*; do
    sed "s|@PREFIX@|$tmp|g" "$u" > "$tmp/units/$(basename "$u")"
  done
  cp "$tmp/units/naostack-node@.service" "$tmp/units/naostack-node@health.service"
  systemd-analyze verify "$tmp/units/naostack.service" "$tmp/units/naostack-node@health.service"
  echo "validate: systemd units ok (systemd-analyze verify)"
fi
