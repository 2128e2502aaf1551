#!/usr/bin/env bash
# The long fuzz run of near-degenerate scenes (tests/src/exactness_test.cpp,
# Exactness.FuzzedNearDegenerateScenes): SCENES scenes per seed, for seeds
# FIRST..LAST; each scene is built with Boost, checked, compared with CGAL and
# with a tiled build.  Prints one row per seed; a failing scene's text is in
# the log named on its row.
#   benchmarks/fuzz.sh [BUILD_DIR] [SCENES] [FIRST] [LAST]
set -u
build=${1:-build}; scenes=${2:-1000}; first=${3:-1}; last=${4:-10}
bin="$build/tests/exactness_test"
[ -x "$bin" ] || { echo "fuzz.sh: $bin not built (cmake --build --preset release)" >&2; exit 2; }
printf '%-8s %-8s %-8s %s\n' seed scenes result log
for seed in $(seq "$first" "$last"); do
  log=$(mktemp /tmp/tecm_fuzz_XXXXXX.log)
  start=$(date +%s)
  if TECM_FUZZ_SEED=$seed TECM_FUZZ_SCENES=$scenes "$bin" --gtest_filter='Exactness.FuzzedNearDegenerateScenes' >"$log" 2>&1; then
    printf '%-8s %-8s %-8s %s (%ss)\n' "$seed" "$scenes" ok - $(( $(date +%s) - start ))
    rm -f "$log"
  else
    printf '%-8s %-8s %-8s %s\n' "$seed" "$scenes" FAIL "$log"
  fi
done
