#!/usr/bin/env bash
# The sim look's pictures beside real ones (issue 22): for each new condition a rendered frame
# (left) next to a real NAO image of the same kind (right), composed at doc-build time by
# naostack-sim-frame --beside. The real images are read where they lie (../shared/realimages,
# other people's data: never copied into the repository); the output goes to a build folder.
# Usage: scripts/sim-look-figures.sh [BUILD_DIR [REALIMAGES_DIR [OUT_DIR]]]
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
real="${2:-../shared/realimages}"
out="${3:-$build/docs-figures}"
frame="$build/bin/naostack-sim-frame"
[ -x "$frame" ] || { echo "sim-look-figures: $frame missing (ninja -C $build naostack-sim-frame)" >&2; exit 1; }
[ -d "$real" ] || { echo "sim-look-figures: no real images at $real" >&2; exit 1; }
mkdir -p "$out"
# condition | scenario | t | camera | real image
while read -r name scenario t camera image; do
  [ -z "$name" ] && continue
  "$frame" --scenario "config/scenarios/$scenario.yaml" --t "$t" --camera "$camera" \
    --beside "$real/$image" --side-png "$out/$name.png" --scale 0.5
  echo "$out/$name.png: $scenario t=$t $camera | $image"
done <<'LIST'
nao_robots           nao_crowded         3  upper hulks/unlabelled/00276_RGB.png
mown_carpet_wear     nao_crowded         12 lower hulks/unlabelled/00189_RGB.png
people_furniture     nao_crowded         9  upper hulks/unlabelled/00284_RGB.png
overexposed          nao_overexposed     3  upper hulks/unlabelled/00254_RGB.png
dim_jpeg             nao_dim             3  upper hulks/unlabelled/00285_RGB.png
sun_shadows          nao_sun_shadows     3  upper hulks/unlabelled/00558_RGB.png
fallen_walking       nao_fallen_walking  3  upper hulks/unlabelled/00253_RGB.png
drift_jpeg_blur      nao_drift_jpeg      8  upper uva/red1_punt2_top.jpg
LIST
