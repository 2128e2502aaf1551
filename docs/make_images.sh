#!/usr/bin/env bash
# Regenerates the pictures of docs/USER_GUIDE.md with `tiled_ecm render`.
#   docs/make_images.sh [BUILD_DIR]      (default build)
set -euo pipefail
cd "$(dirname "$0")/.."
T=${1:-build}/tiled_ecm
out=docs/images
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

"$T" gen city 60 -o "$work/city.pri" >/dev/null
"$T" "$work/city.pri" -q --tile 64 -o "$work/city.ecm.h5"
"$T" render "$work/city.ecm.h5" -o "$out/city_tiles.png" --width 800 --tiles -q
"$T" render "$work/city.ecm.h5" -o "$out/city_clearance.png" --width 800 --clearance --markers off -q

cat > "$work/apex.pri" <<'PRI'
boundary 0 20 100 20 100 100 0 100
point 50 60
rect 44 85 56 95
polyline 10 90 30 70
PRI
"$T" "$work/apex.pri" -q -o "$work/apex.ecm.h5"
"$T" render "$work/apex.ecm.h5" -o "$out/pieces.png" --width 600 --view -5 15 105 105 -q

"$T" gen plaza -o "$work/plaza.pri" >/dev/null
"$T" "$work/plaza.pri" -q -o "$work/plaza.ecm.h5"
"$T" render "$work/plaza.ecm.h5" -o "$out/plaza.png" --width 600 -q
"$T" render "$work/plaza.ecm.h5" -o "$out/plaza_zoom.png" --width 800 --view 300 300 2300 1550 --clearance-range 0 60 --markers off -q
ls -l "$out"
