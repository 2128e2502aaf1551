#!/usr/bin/env bash
# The long tile-level fuzz run (tests/tiler/tile_fuzz_test.cpp,
# TileFuzz.SmallOddTilesEqualTheSingleTileWithBoostAndCgal): SCENES random
# mixed scenes per seed, for seeds FIRST..LAST, each cut into small odd tiles
# (1 to 999 grid steps) and built with Boost and with CGAL; every build must
# complete and equal --tile 0.  One row per seed; a failing scene's text is
# in the log named on its row.
#   benchmarks/tile_fuzz.sh [BUILD_DIR] [SCENES] [FIRST] [LAST]
set -u
build=${1:-build}; scenes=${2:-1000}; first=${3:-1}; last=${4:-10}
bin="$build/tests/tile_fuzz_test"
[ -x "$bin" ] || { echo "tile_fuzz.sh: $bin not built (cmake --build --preset release)" >&2; exit 2; }
printf '%-8s %-8s %-8s %s\n' seed scenes result log
status=0
for seed in $(seq "$first" "$last"); do
  log=$(mktemp /tmp/tecm_tile_fuzz_XXXXXX.log)
  start=$(date +%s)
  if TECM_TILE_FUZZ_SEED=$seed TECM_TILE_FUZZ_SCENES=$scenes "$bin" >"$log" 2>&1; then
    printf '%-8s %-8s %-8s %s (%ss)\n' "$seed" "$scenes" ok - $(( $(date +%s) - start ))
    rm -f "$log"
  else
    printf '%-8s %-8s %-8s %s\n' "$seed" "$scenes" FAIL "$log"
    status=1
  fi
done
exit $status
