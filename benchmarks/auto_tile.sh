#!/usr/bin/env bash
# --tile auto against the alternatives (issue 23): for each scene and thread
# count, the default build (--tile auto), the single tile (--tile 0) and fixed
# tile sizes, each in a fresh process, then the default's wall time over the
# best of the others from the same run (the target: at most 1.1).
#
#   benchmarks/auto_tile.sh [BUILD_DIR] [SCENES] [ROUNDS]
#   SCENES: quick | full | city1m | huge (default full); ROUNDS: how many
#   times each configuration runs, its fastest taken (default 2; huge 1)
#
# quick: the stars of the issue (256 and 4096 vertices) and a city of ~11k
#        segments (gen city 1000).
# full:  quick, then a city of ~1M segments (gen city 180000: 1,017,320).
# city1m: the ~1M-segment city alone.
# huge:  gen huge 10000000 (about 20M sites) on 2 and 1 threads, without
#        --tile 0 (380 s and 5.5 GiB on this machine: benchmarks/scaling.sh has
#        it); about 35 minutes.
set -euo pipefail
build=${1:-build}
mode=${2:-full}
rounds=${3:-}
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
  full) scenes=("${quick[@]}" "city 180000 1 512 1024 2048 4096" "city 180000 2 512 1024 2048 4096") ;;
  city1m) scenes=("city 180000 1 512 1024 2048 4096" "city 180000 2 512 1024 2048 4096") ;;
  huge) scenes=("huge 10000000 2 1024 2048 4096" "huge 10000000 1 1024 4096"); zero= ;;
  *) echo "auto_tile.sh: SCENES is quick, full, city1m or huge" >&2; exit 2 ;;
esac
[[ -n $rounds ]] || { [[ $mode == huge ]] && rounds=1 || rounds=2; }
[[ $rounds =~ ^[1-9][0-9]*$ ]] || { echo "auto_tile.sh: ROUNDS $rounds: expected a count >= 1" >&2; exit 2; }

run() {  # run ARGS...: sets wall cpu rss tiles chosen
  /usr/bin/time -f "%e %U %S %M" -o "$work/time" "$bin" "$@" -o "$work/out.h5" >"$work/out" 2>"$work/err" ||
    { echo "auto_tile.sh: failed: $bin $*" >&2; cat "$work/err" >&2; exit 1; }
  read -r wall user sys kb <"$work/time"
  cpu=$(awk -v u="$user" -v s="$sys" 'BEGIN { printf "%.2f", u + s }')
  rss=$((kb / 1024))
  tiles=$(sed -n 's/^  \([0-9]*\) x \([0-9]*\) tiles of \([^ ]*\) world units.*/\1x\2 of \3/p' "$work/out")
  tiles=${tiles:-one}
}

printf '| scene | threads | --tile | tiles | wall s (each round) | CPU s | peak MiB |\n|---|---|---|---|---|---|---|\n'
for scene in "${scenes[@]}"; do
  read -r family size threads fixed <<<"$scene"
  pri="$work/$family$size.pri"
  [[ -f $pri ]] || { rm -f "$work"/*.pri; "$bin" gen "$family" "$size" -o "$pri" >/dev/null; }
  # Every configuration once per round, the rounds one after another, so
  # that the machine's drift reaches them all alike; each one's best round
  # is what the ratio takes.
  configs=(auto $zero $fixed)
  declare -A least=() walls=() cpus=() rsss=() tiless=()
  for ((round = 1; round <= rounds; ++round)); do
    for tile in "${configs[@]}"; do
      if [[ $tile == auto ]]; then run "$pri" --threads "$threads"; else run "$pri" --threads "$threads" --tile "$tile"; fi
      walls[$tile]="${walls[$tile]:+${walls[$tile]}, }$wall"
      least[$tile]=$(awk -v a="${least[$tile]:-$wall}" -v b="$wall" 'BEGIN { print (b < a ? b : a) }')
      cpus[$tile]=$cpu rsss[$tile]=$rss tiless[$tile]=$tiles
    done
  done
  best=
  for tile in "${configs[@]}"; do
    printf '| %s %s | %s | %s | %s | %s | %s | %s |\n' "$family" "$size" "$threads" "$tile" "${tiless[$tile]}" \
      "${walls[$tile]}" "${cpus[$tile]}" "${rsss[$tile]}"
    [[ $tile == auto ]] && continue
    best=$(awk -v a="${best:-${least[$tile]}}" -v b="${least[$tile]}" 'BEGIN { print (b < a ? b : a) }')
  done
  printf '| %s %s | %s | **auto / best** | | **%.2f** | | |\n' "$family" "$size" "$threads" \
    "$(awk -v d="${least[auto]}" -v b="$best" 'BEGIN { print d / b }')"
  unset least walls cpus rsss tiless
done
