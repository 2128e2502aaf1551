#!/usr/bin/env bash
# Route queries (issue 19): queries per second and route lengths of `tiled_ecm
# path --queries` for random start/goal pairs on a city, at radius 0 and a
# radius near the median street half-width, on 1 and 2 threads; and the
# shortest path for the disk (--shortest) against the route along the ECM.
# Where build/benchmarks/detour_paths was built (Debian's librecast-dev), the
# same pairs through a tiled Recast/Detour navmesh of the same obstacles
# (cell 1/10 of the median street, the same agent radius): queries per
# second, how often each finds a path the other does not, and the ratio of
# the path lengths where both do.  Pairs whose start or goal the disk does
# not fit at (for the ECM) are left out of that comparison: Detour moves
# such an end onto its nearest polygon.
#
#   benchmarks/path_queries.sh [BUILD_DIR] [CITY_SIZE] [PAIRS]   (default 90000: 509k segments; 10000 pairs)
set -euo pipefail
build=${1:-build}
size=${2:-90000}
pairs=${3:-10000}
bin="$build/tiled_ecm"
[[ -x $bin ]] || { echo "path_queries.sh: build $bin first" >&2; exit 2; }
work=$(mktemp -d "${TMPDIR:-/tmp}/tecm_path.XXXXXX")
trap 'rm -rf "$work"' EXIT

"$bin" gen city "$size" -o "$work/city.pri" -q
"$bin" "$work/city.pri" -q -o "$work/city.ecm.h5"
read -r segments half <<< "$(/usr/bin/python3 - "$work/city.ecm.h5" "$pairs" "$work/q.txt" <<'PY'
import random, sys, h5py, numpy as np
f = h5py.File(sys.argv[1], "r")
b = f.attrs["bbox"]
# The median clearance of the ECM's edges (their least clearance): a street's half-width.
half = float(np.median(f["/ecm/edges"]["min_clearance"]))
rng = random.Random(1)
with open(sys.argv[3], "w") as out:
    for _ in range(int(sys.argv[2])):
        out.write("%r %r %r %r\n" % (rng.uniform(b[0], b[2]), rng.uniform(b[1], b[3]),
                                      rng.uniform(b[0], b[2]), rng.uniform(b[1], b[3])))
print(f["/obstacles/segments"].shape[0], half)
PY
)"
echo "gen city $size: $segments segments; $pairs random pairs; median least clearance of an edge $half"
printf '%-8s %-8s %-10s %12s %8s %14s %14s\n' radius threads mode "queries/s" found "mean length" "mean ECM part"
for radius in 0 "$half"; do
  for threads in 1 2; do
    for mode in route shortest; do
      extra=()
      [[ $mode == shortest ]] && extra=(--shortest)
      "$bin" path "$work/city.ecm.h5" --queries "$work/q.txt" --radius "$radius" --threads "$threads" \
        --format json "${extra[@]}" > "$work/out.json" 2> "$work/err"
      qps=$(sed -n 's/.*(\([0-9]*\) queries\/s.*/\1/p' "$work/err")
      /usr/bin/python3 - "$work/out.json" "$radius" "$threads" "$mode" "$qps" <<'PY'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
found = [r for r in rows if r["outcome"] == "found"]
key = "shortest_length" if sys.argv[4] == "shortest" else "length"
mean = sum(r[key] for r in found) / max(1, len(found))
ecm = sum(r["ecm_length"] for r in found) / max(1, len(found))
print("%-8.4g %-8s %-10s %12s %8d %14.2f %14.2f" % (float(sys.argv[2]), sys.argv[3], sys.argv[4], sys.argv[5],
                                                    len(found), mean, ecm))
PY
    done
  done
done

detour="$build/benchmarks/detour_paths"
[[ -x $detour ]] || { echo "(no $detour: install librecast-dev and rebuild for the Detour comparison)"; exit 0; }
cell=$(/usr/bin/python3 -c "print($half / 5)")
echo
echo "Detour (tiled navmesh, 256-cell tiles, cell $cell) against the ECM's shortest path, same pairs"
printf '%-8s %-8s %14s %14s %12s %12s %12s %10s %10s %10s\n' radius threads "ECM queries/s" "Detour q/s" \
  "navmesh s" "both found" "ECM only" "Detour only" "mean ratio" "median"
for radius in 0 "$half"; do
  for threads in 1 2; do
    "$bin" path "$work/city.ecm.h5" --queries "$work/q.txt" --radius "$radius" --threads "$threads" --shortest \
      --format json > "$work/ecm.json" 2> "$work/ecm.err"
    "$detour" "$work/city.ecm.h5" "$work/q.txt" "$radius" "$cell" "$threads" > "$work/detour.txt" 2> "$work/detour.err"
    /usr/bin/python3 - "$work" "$radius" "$threads" <<'PY'
import json, re, statistics, sys
w = sys.argv[1]
ecm = [json.loads(l) for l in open(w + "/ecm.json")]
det = [None if l.strip() == "none" else float(l) for l in open(w + "/detour.txt")]
eq = re.search(r"\((\d+) queries/s", open(w + "/ecm.err").read()).group(1)
de = open(w + "/detour.err").read()
dq = re.search(r"\((\d+) queries/s\)", de).group(1)
ds = re.search(r"polygons in ([0-9.]+) s", de).group(1)
fair = [(e, d) for e, d in zip(ecm, det) if e["outcome"] in ("found", "no_path")]
both = [(e["shortest_length"], d) for e, d in fair if e["outcome"] == "found" and d is not None]
only_e = sum(1 for e, d in fair if e["outcome"] == "found" and d is None)
only_d = sum(1 for e, d in fair if e["outcome"] != "found" and d is not None)
r = [d / e for e, d in both if e > 0]
print("%-8.4g %-8s %14s %14s %12s %12d %12d %10d %10.4f %10.4f" % (float(sys.argv[2]), sys.argv[3], eq, dq, ds, len(both),
      only_e, only_d, statistics.mean(r) if r else 0, statistics.median(r) if r else 0))
PY
  done
done
