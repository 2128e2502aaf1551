#!/usr/bin/env bash
# What a sparse tile costs (issue 23): scenes made of mostly empty tiles,
# built at a small fixed --tile, with the per-tile seconds of /tiles split by
# kind: skipped (iterations 0: no site meets the core, which is not free
# space), free tiles owning no node (empty free space), and the rest.  Also
# the default build (--tile auto) of the same scene for comparison.
#
#   benchmarks/sparse_tiles.sh [BUILD_DIR]
#
# sea:   a 100 km square, all sea but a 20 km harbour with an island (most
#        tiles lie inside the sea obstacle);
# field: the same square, empty but for 25 small buildings (most tiles are
#        empty free space);
# star:  gen random 256, a star spanning about 2M units (the issue's scene).
# Needs /usr/bin/python3 with h5py (Debian python3-h5py).
set -euo pipefail
build=${1:-build}
bin="$build/tiled_ecm"
[[ -x $bin ]] || { echo "sparse_tiles.sh: build $bin first" >&2; exit 2; }
work=$(mktemp -d "${TMPDIR:-/tmp}/tecm_sparse.XXXXXX")
trap 'rm -rf "$work"' EXIT
cat >"$work/sea.pri" <<'PRI'
boundary 0 0 100000 0 100000 100000 0 100000
polygon 1000 1000 99000 1000 99000 99000 1000 99000
hole 40000 40000 60000 40000 60000 60000 40000 60000
rect 48000 47000 52000 53000
PRI
{
  echo "boundary 0 0 100000 0 100000 100000 0 100000"
  for i in 0 1 2 3 4; do for j in 0 1 2 3 4; do
    echo "rect $((i * 20000 + 9000)) $((j * 20000 + 9000)) $((i * 20000 + 9300)) $((j * 20000 + 9200))"
  done; done
} >"$work/field.pri"
"$bin" gen random 256 -o "$work/star.pri" >/dev/null

printf '| scene | --tile | tiles | skipped | µs per skipped tile | empty free tiles | µs per empty free tile | µs per other tile | wall s | --tile auto wall s |\n'
printf '|---|---|---|---|---|---|---|---|---|---|\n'
for config in "sea 250" "field 250" "star 4096"; do
  read -r scene tile <<<"$config"
  start=$(date +%s.%N)
  "$bin" "$work/$scene.pri" --tile "$tile" --threads 1 -q -o "$work/out.h5"
  wall=$(awk -v s="$start" -v e="$(date +%s.%N)" 'BEGIN { printf "%.2f", e - s }')
  start=$(date +%s.%N)
  "$bin" "$work/$scene.pri" --threads 1 -q -o "$work/auto.h5"
  auto=$(awk -v s="$start" -v e="$(date +%s.%N)" 'BEGIN { printf "%.2f", e - s }')
  /usr/bin/python3 - "$work/out.h5" "$scene" "$tile" "$wall" "$auto" <<'PY'
import sys
import h5py
path, scene, tile, wall, auto = sys.argv[1:]
t = h5py.File(path, "r")["tiles"][...]
skipped = t["iterations"] == 0
empty = (~skipped) & (t["nodes"] == 0)
other = ~(skipped | empty)
def us(mask):
    return f"{1e6 * t['seconds'][mask].mean():.1f}" if mask.any() else "-"
print(f"| {scene} | {tile} | {len(t)} | {skipped.sum()} | {us(skipped)} | {empty.sum()} | {us(empty)} | {us(other)} | {wall} | {auto} |")
PY
done
