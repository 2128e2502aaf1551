#!/usr/bin/env bash
# The GPU backend against the resolution, like the study's resolution table,
# but with exactness per tile: for each --gpu-resolution, the seconds per
# backend call (tile window) of drawing, reading back, extraction (pixels to
# vertex candidates) and validation (proving vertices and edges, completing
# what the pixels missed), the fallback rate (tiles whose diagram is Boost's
# because it could not be proven), vertices completed per call, and the whole
# build against the Boost backend on the same scene in the same run; "same"
# is `tiled_ecm diff` of the two files (always yes: a tile is proven or is
# Boost's).
#
#   benchmarks/gpu/resolution.sh [build/tiled_ecm] [FAMILY SIZE] [TILE] [RESOLUTIONS]
#   benchmarks/gpu/resolution.sh build/tiled_ecm "city 3000" 0 "1024 2048 4096 8192 16384"
#
# TILE is in world units (0: the whole scene as one tile).  THREADS=N sets
# --threads (default: all cores).
set -euo pipefail
bin=${1:-build/tiled_ecm}
spec=${2:-city 3000}
tile=${3:-0}
resolutions=${4:-1024 2048 4096 8192 16384}
threads=${THREADS:-0}
py=/usr/bin/python3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

set -- $spec
scene="$work/scene.pri"
"$bin" gen "$@" -o "$scene" > /dev/null
/usr/bin/time -f '%e %M' -o "$work/time" "$bin" "$scene" -q --tile "$tile" --threads "$threads" -o "$work/boost.h5" \
  --stats "$work/boost.json"
read -r boost_s boost_kib < "$work/time"
device=$("$bin" "$scene" -q --tile 0 --backend gpu --gpu-resolution 16 -o "$work/probe.h5" --stats "$work/probe.json" \
  && $py -c "import json; print(json.load(open('$work/probe.json'))['build']['gpu']['device'])")
echo "scene: gen $spec, tile $tile, threads $threads; device: $device"
echo "boost: $boost_s s, $((boost_kib / 1024)) MiB"
printf '%7s %6s %9s %9s %9s %9s %9s %9s %9s %8s %8s %5s\n' px calls draw/call read/call extr/call valid/call \
  fallback% complet/c build_s vs_boost MiB same
for r in $resolutions; do
  out="$work/gpu_$r.h5"
  if ! /usr/bin/time -f '%e %M' -o "$work/time" "$bin" "$scene" -q --tile "$tile" --threads "$threads" --backend gpu \
      --gpu-resolution "$r" -o "$out" --stats "$work/gpu_$r.json" 2> "$work/err"; then
    printf '%7s  failed: %s\n' "$r" "$(tail -1 "$work/err")"
    continue
  fi
  read -r seconds kib < "$work/time"
  if "$bin" diff "$work/boost.h5" "$out" > /dev/null; then same=yes; else same=NO; fi
  $py - "$work/gpu_$r.json" "$r" "$seconds" "$boost_s" "$((kib / 1024))" "$same" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
g = j['build']['gpu']
calls = max(1, g['calls'])
s = g['seconds']
tiles = max(1, j['tiles']['count'])
print('%7s %6d %9.4f %9.4f %9.4f %9.4f %9.1f %9.1f %9s %8.2f %8s %5s' % (
    sys.argv[2], g['calls'], s['draw'] / calls, s['readback'] / calls, s['extraction'] / calls, s['validation'] / calls,
    100.0 * j['build']['fallback_tiles'] / tiles, g['completions'] / calls, sys.argv[3],
    float(sys.argv[3]) / float(sys.argv[4]), sys.argv[5], sys.argv[6]))
PY
done
