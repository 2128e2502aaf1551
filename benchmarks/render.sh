#!/usr/bin/env bash
# Rendering a huge world (issue 7): seconds and peak memory of `tiled_ecm
# render` for a full view and a zoomed --view, PNG and SVG, next to the build's
# own peak and the file's size.
#
#   benchmarks/render.sh [build/tiled_ecm] [SEGMENTS]     (default 10000000)
set -euo pipefail
bin=${1:-build/tiled_ecm}
segments=${2:-10000000}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

"$bin" gen huge "$segments" --scale 3 -o "$work/huge.pri" > /dev/null
/usr/bin/time -f '%e %M' -o "$work/time" "$bin" "$work/huge.pri" -q --tile 4096 -o "$work/huge.ecm.h5"
read -r seconds kib < "$work/time"
mib=$(( $(stat -c %s "$work/huge.ecm.h5") / 1048576 ))
printf '%-44s %9s %9s\n' "step" seconds "peak MiB"
printf '%-44s %9s %9d   (file %d MiB)\n' "build huge $segments, tile 4096" "$seconds" $((kib / 1024)) "$mib"
# The world's centre, 1600 x 1000 units around it: a street-level view.
read -r x0 y0 x1 y1 < <(h5dump -a /bbox "$work/huge.ecm.h5" | sed -n 's/.*(0): \(.*\)/\1/p' | tr -d ',')
cx=$(echo "($x0 + $x1) / 2" | bc -l); cy=$(echo "($y0 + $y1) / 2" | bc -l)
zoom=$(printf '%.0f %.0f %.0f %.0f' "$(echo "$cx - 800" | bc -l)" "$(echo "$cy - 500" | bc -l)" \
  "$(echo "$cx + 800" | bc -l)" "$(echo "$cy + 500" | bc -l)")
run() {
  local name=$1; shift
  /usr/bin/time -f '%e %M' -o "$work/time" "$bin" render "$work/huge.ecm.h5" -q "$@"
  read -r seconds kib < "$work/time"
  printf '%-44s %9s %9d\n' "$name" "$seconds" $((kib / 1024))
}
run "render full view, 2048 px PNG" -o "$work/full.png" --width 2048
run "render full view, 4096 px PNG, --clearance" -o "$work/full4k.png" --width 4096 --clearance
run "render zoom 1600 x 1000 units, PNG" -o "$work/zoom.png" --width 1600 --view $zoom
run "render zoom, SVG, --clearance --tiles" -o "$work/zoom.svg" --width 1600 --view $zoom --clearance --tiles
