#!/usr/bin/env bash
# Time per site against sites per tile (issue 23): the curve that --tile auto
# is tuned on.  For each scene and thread count, the build at --tile 0 and at
# every power-of-two tile size from SMALLEST world units up to the scene's
# span, each in a fresh process.  Columns: tile (world units; 0 = one tile),
# tiles, sites per tile (sites / tiles), wall seconds, CPU seconds, and
# microseconds of wall time per site.
#
#   benchmarks/tile_curve.sh [BUILD_DIR] [SCENES]   SCENES: quick | full (default full)
#
# quick: city 5000 and aa 64 (a smoke check, seconds).
# full:  city 50000, aa 256 and huge 1000000 (about 565k, 524k and 2M sites).
set -euo pipefail
build=${1:-build}
mode=${2:-full}
bin="$build/tiled_ecm"
[[ -x $bin ]] || { echo "tile_curve.sh: build $bin first" >&2; exit 2; }
[[ -x /usr/bin/time ]] || { echo "tile_curve.sh: needs /usr/bin/time (Debian package time)" >&2; exit 2; }
work=$(mktemp -d "${TMPDIR:-/tmp}/tecm_curve.XXXXXX")
trap 'rm -rf "$work"' EXIT
if [[ $mode == quick ]]; then scenes=("city 5000 64" "aa 64 16"); else
  scenes=("city 50000 128" "aa 256 64" "huge 1000000 512"); fi

run() {  # run ARGS...: sets wall cpu sites tiles
  /usr/bin/time -f "%e %U %S" -o "$work/time" "$bin" "$@" -o "$work/out.h5" >"$work/out" 2>"$work/err" ||
    { echo "tile_curve.sh: failed: $bin $*" >&2; cat "$work/err" >&2; exit 1; }
  read -r wall user sys <"$work/time"
  cpu=$(awk -v u="$user" -v s="$sys" 'BEGIN { printf "%.2f", u + s }')
  sites=$(sed -n 's/.*: \([0-9]*\) sites (.*/\1/p' "$work/out")
  tiles=$(sed -n 's/^  \([0-9]*\) x \([0-9]*\) tiles of .*/\1 \2/p' "$work/out" | awk '{ print $1 * $2 }')
  tiles=${tiles:-1}
}

printf '| scene | threads | tile | tiles | sites per tile | wall s | CPU s | us per site |\n|---|---|---|---|---|---|---|---|\n'
for scene in "${scenes[@]}"; do
  read -r family size smallest <<<"$scene"
  pri="$work/$family$size.pri"
  "$bin" gen "$family" "$size" -o "$pri" >/dev/null
  for t in 1 2; do
    tile=$smallest
    for tile in 0 $(awk -v s="$smallest" 'BEGIN { for (t = s; t <= 65536; t *= 2) print t }'); do
      run "$pri" --tile "$tile" --threads "$t"
      printf '| %s %s | %s | %s | %s | %.0f | %s | %s | %.2f |\n' "$family" "$size" "$t" "$tile" "$tiles" \
        "$(awk -v a="$sites" -v b="$tiles" 'BEGIN { print a / b }')" "$wall" "$cpu" \
        "$(awk -v w="$wall" -v s="$sites" 'BEGIN { print w * 1e6 / s }')"
      [[ $tiles == 1 && $tile != 0 ]] && break
    done
  done
done
