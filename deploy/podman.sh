#!/bin/sh
# Builds the naostack image with podman on a locally made Debian base and runs it once:
#   deploy/podman.sh            base (if missing) + image + run `naostack-node --list`
# Nothing is pulled from a registry: the base is bootstrapped from the Debian archive with
# mmdebstrap and imported (DESIGN.md §7). podman 4.3 here needs runc, cgroupfs and explicit
# ulimits. The build context is a clean clone of HEAD (no build folders, version = HEAD).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
base=localhost/naostack-base:bookworm   # the name deploy/Containerfile builds FROM
image=${NAOSTACK_IMAGE:-localhost/naostack:latest}
work=${NAOSTACK_PODMAN_WORK:-$root/build-podman}
podman="podman --runtime runc --cgroup-manager cgroupfs"
run_opts="--ulimit nofile=1024:1024 --ulimit nproc=1024:1024"

mkdir -p "$work"
if ! $podman image exists "$base"; then
  echo "podman.sh: making $base with mmdebstrap (Debian bookworm, minbase)"
  mmdebstrap --variant=minbase --include=ca-certificates bookworm "$work/base.tar"
  $podman import "$work/base.tar" "$base"
  rm -f "$work/base.tar"
fi

rm -rf "$work/context"
git clone --quiet --depth 1 "file://$root" "$work/context"
echo "podman.sh: building $image from $(git -C "$work/context" rev-parse --short=12 HEAD)"
$podman build --network host $run_opts -f "$work/context/deploy/Containerfile" \
  -t "$image" "$work/context"

echo "podman.sh: running $image"
$podman run --rm --network host --ipc host $run_opts "$image"
echo "podman.sh: ok"
