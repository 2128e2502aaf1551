#!/usr/bin/env bash
# The long fuzz run of near-degenerate scenes (tests/src/exactness_test.cpp,
# Exactness.FuzzedNearDegenerateScenes): SCENES scenes per seed, for seeds
# FIRST..LAST; each scene is built with Boost, checked, compared with CGAL and
# with a tiled build at a tile drawn for it.  Seeds run JOBS at a time (default:
# the cores), each build on one thread.  Prints one row per seed as it ends and
# the totals (with how many of the nodes the floor measures were the exact
# node correctly rounded, and below a seed's row each scene that has a node
# that is not, named, and each whose diagrams validation kept undecided); a
# failing seed's log (the scene's text is in it) is kept and
# named on its row, and the exit status is 1.
#   benchmarks/fuzz.sh [BUILD_DIR] [SCENES] [FIRST] [LAST]
# Environment: JOBS; MAX_CIRCLE (the largest circle, default 2048 vertices: the
# CTest distribution; 32 makes scenes about 8 times cheaper); PLACES=1 scales
# each scene by 10^-4 to 10^4 and moves it up to 10^7 from the origin (drawn
# for it), where the doubles may be as coarse as the grid.
set -u
build=${1:-build}; scenes=${2:-1000}; first=${3:-1}; last=${4:-10}
bin="$build/tests/exactness_test"
[ -x "$bin" ] || { echo "fuzz.sh: $bin not built (cmake --build --preset release)" >&2; exit 2; }
jobs=${JOBS:-$(nproc)}
export TECM_FUZZ_SCENES=$scenes TECM_FUZZ_MAX_CIRCLE=${MAX_CIRCLE:-2048} TECM_FUZZ_PLACES=${PLACES:-0}
[ "$jobs" -gt 1 ] && export TECM_FUZZ_THREADS=1
one_seed() {
  local seed=$1 log start
  log=$(mktemp /tmp/tecm_fuzz_XXXXXX.log)
  start=$(date +%s)
  if TECM_FUZZ_SEED=$seed "$bin" --gtest_filter='Exactness.FuzzedNearDegenerateScenes' >"$log" 2>&1; then
    # "fuzzed: N scenes, R refused as bad input, C compared with CGAL; X of Y nodes ..."
    read -r _ n _ r _ _ _ _ c _ _ _ x _ y _ < <(grep '^fuzzed:' "$log")
    printf '%-8s %-8s %-8s %-8s %-8s %-28s %-8s %-10s %-10s\n' "$seed" "$n" "$r" "$c" ok - $(($(date +%s) - start))s "$y" "$x"
    # The scenes with a node that is not the exact node correctly rounded, named.
    grep -E '^(misrounded|undecided):' "$log" | sed 's/^/  /'
    rm -f "$log"
  else
    printf '%-8s %-8s %-8s %-8s %-8s %-28s %-8s %-10s %-10s\n' "$seed" "$TECM_FUZZ_SCENES" ? ? FAIL "$log" $(($(date +%s) - start))s ? ?
  fi
}
export -f one_seed
export bin
printf '%-8s %-8s %-8s %-8s %-8s %-28s %-8s %-10s %-10s\n' seed scenes refused cgal result log seconds nodes rounded
start=$(date +%s)
# Each row as its seed ends, on standard output; the totals from a copy (a
# tee to /dev/stderr would truncate a log that stderr is redirected to).
rows_file=$(mktemp /tmp/tecm_fuzz_rows_XXXXXX)
seq "$first" "$last" | xargs -P "$jobs" -I{} bash -c 'one_seed {}' | tee "$rows_file"
rows=$(cat "$rows_file")
rm -f "$rows_file"
seeds=$(printf '%s\n' "$rows" | grep -c .)
failed=$(printf '%s\n' "$rows" | grep -c ' FAIL ')
sum() { printf '%s\n' "$rows" | awk -v k="$1" '$5 == "ok" { s += $k } END { print s + 0 }'; }
printf 'total: %s seeds, %s scenes built, checked and tiled (%s refused as bad input, %s also compared with CGAL; largest circle %s), %s failed seed(s), %ss, %s jobs; %s of %s nodes the exact node correctly rounded\n' \
  "$seeds" $(($(sum 2) - $(sum 3))) "$(sum 3)" "$(sum 4)" "$TECM_FUZZ_MAX_CIRCLE$([ "$TECM_FUZZ_PLACES" != 0 ] && echo "; placed")" "$failed" $(($(date +%s) - start)) "$jobs" "$(sum 9)" "$(sum 8)"
[ "$failed" -eq 0 ]
