#!/usr/bin/env bash
# Batch preprocessing (issue 20): `tiled_ecm batch` against a shell loop that
# runs `tiled_ecm` once per level with --threads, on the same generated
# levels (cities of about 1k to 20k segments), same machine, same run; then
# batch again, which skips every level.  Prints a table.
#
#   benchmarks/batch.sh [BUILD_DIR] [LEVELS] [THREADS]   (default 1000 levels, 2 threads)
set -euo pipefail
build=${1:-build}
levels=${2:-1000}
threads=${3:-2}
bin="$build/tiled_ecm"
[[ -x $bin ]] || { echo "batch.sh: build $bin first" >&2; exit 2; }
work=$(mktemp -d "${TMPDIR:-/tmp}/tecm_batch.XXXXXX")
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/levels" "$work/loop"

# City SIZE 180 gives about 1k segments, 3600 about 20k.
for ((i = 0; i < levels; i++)); do
  size=$((180 + (i * 7919) % 3421))
  "$bin" gen city "$size" --seed "$((i + 1))" -q -o "$work/levels/level$i.pri"
done
segments=$(cat "$work"/levels/*.pri | grep -c '^\(polygon\|rect\|polyline\|segment\)' || true)

now() { date +%s.%N; }
t0=$(now)
for f in "$work"/levels/*.pri; do
  b=$(basename "$f" .pri)
  "$bin" "$f" -q --threads "$threads" -o "$work/loop/$b.ecm.h5"
done
t1=$(now)
"$bin" batch "$work/levels" -o "$work/out" -q --threads "$threads"
t2=$(now)
"$bin" batch "$work/levels" -o "$work/out" -q --threads "$threads"
t3=$(now)
# The same ECMs either way (a sample).
for i in 0 $((levels / 2)) $((levels - 1)); do
  "$bin" diff -q "$work/loop/level$i.ecm.h5" "$work/out/level$i.ecm.h5"
done

/usr/bin/python3 - "$levels" "$threads" "$t0" "$t1" "$t2" "$t3" "$segments" <<'PY'
import sys
n, threads = int(sys.argv[1]), int(sys.argv[2])
t0, t1, t2, t3 = map(float, sys.argv[3:7])
loop, batch, skip = t1 - t0, t2 - t1, t3 - t2
print(f"{n} city levels, {int(sys.argv[7])} obstacles in all, {threads} threads")
print("| run | seconds | levels/s |")
print("|---|---|---|")
print(f"| shell loop, tiled_ecm --threads {threads} per level | {loop:.2f} | {n / loop:.1f} |")
print(f"| tiled_ecm batch --threads {threads} | {batch:.2f} | {n / batch:.1f} |")
print(f"| tiled_ecm batch again (every level skipped) | {skip:.2f} | {n / skip:.1f} |")
print(f"batch / loop levels per second: {loop / batch:.2f}x")
PY
