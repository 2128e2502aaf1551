#!/usr/bin/env bash
# --tile auto against the alternatives (issue 23): for each scene and thread
# count, the default build (--tile auto), the single tile (--tile 0) and fixed
# tile sizes, each in a fresh process, then the default's wall time over the
# best of the others from the same run (the target: at most 1.1).
#
#   benchmarks/auto_tile.sh [BUILD_DIR] [SCENES]   SCENES: quick | full | huge (default full)
#
# quick: the stars of the issue (256 and 4096 vertices) and a city of ~11k
#        segments (gen city 1000).
# full:  quick, then a city of ~1M segments (gen city 90000).
# huge:  gen huge 10000000 (about 20M sites) on 2 threads, without --tile 0
#        (380 s and 5.5 GiB on this machine: benchmarks/scaling.sh has it);
#        about 15 minutes.
set -euo pipefail
build=${1:-build}
mode=${2:-full}
bin="$build/tiled_ecm"
[[ -x $bin ]] || { echo "auto_tile.sh: build $bin first" >&2; exit 2; }
[[ -x /usr/bin/time ]] || { echo "auto_tile.sh: needs /usr/bin/time (Debian package time)" >&2; exit 2; }
work=$(mktemp -d "${TMPDIR:-/tmp}/tecm_auto.XXXXXX")
trap 'rm -rf "$work"' EXIT
# family size threads fixed tiles (world units; the default and 0 always run)
quick=("random 256 1 4096 65536" "random 256 2 4096 65536" "random 4096 1 4096 65536" "random 4096 2 4096 65536"
       "city 1000 1 256 1024" "city 1000 2 256 1024")
zero=0  # the single tile runs unless the mode says not
case $mode in
  quick) scenes=("${quick[@]}") ;;
  full) scenes=("${quick[@]}" "city 90000 1 512 1024 2048 4096" "city 90000 2 512 1024 2048 4096") ;;
  huge) scenes=("huge 10000000 2 2048 4096"); zero= ;;
  *) echo "auto_tile.sh: SCENES is quick, full or huge" >&2; exit 2 ;;
esac

run() {  # run ARGS...: sets wall cpu rss tiles chosen
  /usr/bin/time -f "%e %U %S %M" -o "$work/time" "$bin" "$@" -o "$work/out.h5" >"$work/out" 2>"$work/err" ||
    { echo "auto_tile.sh: failed: $bin $*" >&2; cat "$work/err" >&2; exit 1; }
  read -r wall user sys kb <"$work/time"
  cpu=$(awk -v u="$user" -v s="$sys" 'BEGIN { printf "%.2f", u + s }')
  rss=$((kb / 1024))
  tiles=$(sed -n 's/^  \([0-9]*\) x \([0-9]*\) tiles of \([^ ]*\) world units.*/\1x\2 of \3/p' "$work/out")
  tiles=${tiles:-one}
}

printf '| scene | threads | --tile | tiles | wall s | CPU s | peak MiB |\n|---|---|---|---|---|---|---|\n'
for scene in "${scenes[@]}"; do
  read -r family size threads fixed <<<"$scene"
  pri="$work/$family$size.pri"
  [[ -f $pri ]] || { rm -f "$work"/*.pri; "$bin" gen "$family" "$size" -o "$pri" >/dev/null; }
  run "$pri" --threads "$threads"
  default=$wall
  printf '| %s %s | %s | auto | %s | %s | %s | %s |\n' "$family" "$size" "$threads" "$tiles" "$wall" "$cpu" "$rss"
  best=
  for tile in $zero $fixed; do
    run "$pri" --threads "$threads" --tile "$tile"
    printf '| %s %s | %s | %s | %s | %s | %s | %s |\n' "$family" "$size" "$threads" "$tile" "$tiles" "$wall" "$cpu" "$rss"
    best=$(awk -v a="${best:-$wall}" -v b="$wall" 'BEGIN { print (b < a ? b : a) }')
  done
  printf '| %s %s | %s | **auto / best** | | **%.2f** | | |\n' "$family" "$size" "$threads" \
    "$(awk -v d="$default" -v b="$best" 'BEGIN { print d / b }')"
done
