#!/usr/bin/env bash
# Backend comparison like the study's (issue 5): for scene families at
# growing sizes, per backend: whole-build seconds, peak RSS, ECM vertex count,
# and Held's imprecision (mean, max) from `tiled_ecm check`, plus whether the
# two backends' ECMs are the same (`tiled_ecm diff`).  Each builds the whole
# scene as one tile (--tile 0), as the study ran its backends.
#
#   benchmarks/backends.sh [build/tiled_ecm] [small|full]
#   CASES="aa 64,city 1000" benchmarks/backends.sh build/tiled_ecm    (chosen cases)
set -euo pipefail
bin=${1:-build/tiled_ecm}
size=${2:-small}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

if [ -n "${CASES:-}" ]; then
  IFS=, read -r -a cases <<< "$CASES"    # CASES="aa 64,city 1000"
elif [ "$size" = full ]; then
  cases=("aa 32" "aa 128" "aa 512" "city 1000" "city 10000" "city 100000" "random 1000" "random 10000" "random 30000"
         "degpoints 64" "degpoints 729" "degsegments 64" "degsegments 729" "mccmp 16")
else
  cases=("aa 64" "city 2000" "random 2000" "degpoints 512" "degsegments 512" "mccmp 8")
fi

printf '%-18s %-6s %9s %9s %9s %11s %11s %s\n' scene backend seconds MiB vertices held_mean held_max same
for c in "${cases[@]}"; do
  set -- $c
  scene="$work/$1_$2.pri"
  "$bin" gen "$1" "$2" -o "$scene" > /dev/null
  for backend in boost cgal; do
    out="$work/$1_$2.$backend.ecm.h5"
    /usr/bin/time -f '%e %M' -o "$work/time" "$bin" "$scene" -q --tile 0 --backend "$backend" -o "$out"
    read -r seconds kib < "$work/time"
    vertices=$(h5dump -H -d /ecm/vertices "$out" | sed -n 's/.*SIMPLE { ( \([0-9]*\) ).*/\1/p' | head -1)
    held=$("$bin" check "$scene" "$out" | sed -n 's/.*mean \([^,]*\), max \(.*\)/\1 \2/p')
    same=""
    if [ "$backend" = cgal ]; then
      if "$bin" diff "$work/$1_$2.boost.ecm.h5" "$out" > /dev/null; then same=yes; else same=NO; fi
    fi
    printf '%-18s %-6s %9s %9.0f %9s %11s %11s %s\n' "$c" "$backend" "$seconds" "$((kib / 1024))" "$vertices" $held "$same"
  done
done
