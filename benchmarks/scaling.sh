#!/usr/bin/env bash
# The tiled build's scaling table (issue 4): for each scene, the single-tile
# build, Boost's bare single-threaded construct_voronoi, and the tiled build
# for every tile size and thread count, each in a fresh process.  Columns:
# wall seconds, CPU seconds (user + system), peak RSS (MiB), and ratios
# against the single-tile build of the same run.
#
#   benchmarks/scaling.sh [BUILD_DIR] [SCENES]    SCENES: quick | full (default full)
#
# quick: city of ~200k segments, tiles 1024 and 4096, for a smoke check.
# full:  city ~1M and ~4M segments and huge 10M, tiles 1024 / 4096 / 16384.
# Scenes are scaled (--scale 3) so that a 4096 tile holds about 25k sites.
# Uses /usr/bin/time; scenes are written to $TMPDIR (several GB for full).
set -euo pipefail
build=${1:-build}
mode=${2:-full}
bin="$build/tiled_ecm"
bare="$build/benchmarks/bare_voronoi"
[[ -x $bin && -x $bare ]] || { echo "scaling.sh: build $bin and $bare first" >&2; exit 2; }
[[ -x /usr/bin/time ]] || { echo "scaling.sh: needs /usr/bin/time (Debian package time)" >&2; exit 2; }
command -v bc >/dev/null || { echo "scaling.sh: needs bc (Debian package bc)" >&2; exit 2; }
work=$(mktemp -d "${TMPDIR:-/tmp}/tecm_scaling.XXXXXX")
trap 'rm -rf "$work"' EXIT

if [[ $mode == quick ]]; then
  scenes=("city 35000"); tiles=(1024 4096)
else
  scenes=("city 177000" "city 708000" "huge 10000000"); tiles=(1024 4096 16384)
fi
threads=(1 2)

# run LABEL ARGS...: prints "wall cpu rss" of one command.
measure() {
  /usr/bin/time -f "%e %U %S %M" -o "$work/time" "$@" >"$work/out" 2>"$work/err" ||
    { echo "scaling.sh: failed: $*" >&2; cat "$work/err" >&2; exit 1; }
  read -r wall user sys kb <"$work/time"
  echo "$wall $(echo "$user + $sys" | bc) $((kb / 1024))"
}

printf '| scene | segments | build | threads | wall s | CPU s | peak MiB | wall / single | CPU / single | RSS / single | tiles | grew |\n'
printf '|---|---|---|---|---|---|---|---|---|---|---|---|\n'
for scene in "${scenes[@]}"; do
  read -r family size <<<"$scene"
  pri="$work/$family$size.pri"
  "$bin" gen "$family" "$size" --scale 3 -o "$pri" >/dev/null
  read -r sw sc sr <<<"$(measure "$bin" "$pri" --tile 0 --threads 1 -o "$work/single.h5")"
  segs=$(sed -n 's/.* sites (\([0-9]*\) points, \([0-9]*\) segments).*/\2/p' "$work/out")
  printf '| %s %s | %s | single tile | 1 | %s | %s | %s | 1 | 1 | 1 | 1 | 0 |\n' "$family" "$size" "$segs" "$sw" "$sc" "$sr"
  read -r bw br nsites < <("$bare" "$pri")
  printf '| %s %s | %s | bare construct_voronoi | 1 | %s | %s | %s | %.2f | %.2f | %.2f | | |\n' "$family" "$size" "$segs" \
    "$bw" "$bw" "${br%.*}" "$(echo "$bw / $sw" | bc -l)" "$(echo "$bw / $sc" | bc -l)" "$(echo "${br%.*} / $sr" | bc -l)"
  # Every tile size and thread count with the learned first halo (the
  # default), then tile 4096 with a fixed halo of tile/8 (--overlap 512).
  configs=()
  for tile in "${tiles[@]}"; do for t in "${threads[@]}"; do configs+=("$tile $t auto"); done; done
  configs+=("4096 2 512")
  for config in "${configs[@]}"; do
      read -r tile t overlap <<<"$config"
      extra=(); label="tile $tile"
      if [[ $overlap != auto ]]; then extra=(--overlap "$overlap"); label="tile $tile, --overlap $overlap"; fi
      read -r w c r <<<"$(measure "$bin" "$pri" --tile "$tile" --threads "$t" "${extra[@]}" -o "$work/tiled.h5")"
      info=$(sed -n 's/^  \([0-9]*\) x \([0-9]*\) tiles.*; \([0-9]*\) grew.*/\1x\2 \3/p' "$work/out")
      "$bin" diff "$work/single.h5" "$work/tiled.h5" >/dev/null ||
        { echo "scaling.sh: tiled ECM differs from the single tile ($scene, tile $tile)" >&2; exit 1; }
      printf '| %s %s | %s | %s | %s | %s | %s | %s | %.2f | %.2f | %.2f | %s | %s |\n' "$family" "$size" "$segs" "$label" "$t" \
        "$w" "$c" "$r" "$(echo "$w / $sw" | bc -l)" "$(echo "$c / $sc" | bc -l)" "$(echo "$r / $sr" | bc -l)" ${info:-"? ?"}
  done
done
