#!/usr/bin/env bash
# CTest smoke test of detour_paths (bench.detour_paths): Detour's straight
# paths against lengths worked by hand, in an empty room (the line) and
# around a square (two tangents to its near corners and its side), within
# 2% (the navmesh is voxels of 0.5).
#
#   benchmarks/detour_smoke.sh TILED_ECM DETOUR_PATHS
set -euo pipefail
tecm=$1 detour=$2
work=$(mktemp -d "${TMPDIR:-/tmp}/tecm_detour.XXXXXX")
trap 'rm -rf "$work"' EXIT
printf 'pri 1\nboundary 0 0 100 0 100 60 0 60\nrect 40 20 60 40\n' > "$work/room.pri"
"$tecm" "$work/room.pri" -q -o "$work/room.ecm.h5"
printf '10 10 30 50\n10 30 90 30\n' > "$work/q.txt"
"$detour" "$work/room.ecm.h5" "$work/q.txt" 0 0.5 > "$work/out.txt"
/usr/bin/python3 - "$work/out.txt" <<'PY'
import math, sys
got = [l.strip() for l in open(sys.argv[1])]
want = [math.hypot(20, 40), 2 * math.sqrt(1000) + 20]
assert len(got) == len(want), got
for g, w in zip(got, want):
    assert g != "none" and abs(float(g) - w) <= 0.02 * w, (g, w)
print("detour_smoke: lengths", got, "against", ["%.4f" % w for w in want])
PY
